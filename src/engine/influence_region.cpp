#include "engine/influence_region.h"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>

namespace pcl_ipd {
namespace detail {
namespace {

// Orders the angles between u and v seen along n (both projected onto the plane normal to n):
// minus the cosine grows with the angle over [0, pi], and needs no atan2.
double projectedAngleKey(const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                         const Eigen::Vector3d& n) {
  const Eigen::Vector3d a = u - u.dot(n) * n, b = v - v.dot(n) * n;
  const double len2 = a.squaredNorm() * b.squaredNorm();
  return len2 > 0 ? -a.dot(b) / std::sqrt(len2) : -1.0; // a zero projection: angle 0
}

// Renewal at `apex`: among its other edges those in front of F1 and inside `face`, the one
// making the smallest angle with the active edge bounds the free sector (docs/algorithm.md §3).
bool renewal(const MeshState& mesh, const std::vector<Eigen::Vector3d>& pos, int apex, int other,
             const InfluenceRegion& r, const Eigen::Vector3d& face, const Eigen::Vector3d& nij,
             Eigen::Vector3d& towards) {
  const Eigen::Vector3d& pa = pos[apex];
  const Eigen::Vector3d along = pos[other] - pa;
  double best = std::numeric_limits<double>::max();
  mesh.forEachEdge(apex, [&](int, int h) {
    if (h == other) return;
    const Eigen::Vector3d d = pos[h] - pa;
    if (r.n1.dot(pos[h] - r.pi) <= r.eps || face.dot(d) <= r.eps) return;
    const double a = projectedAngleKey(along, d, nij);
    if (a < best) {
      best = a;
      towards = d;
    }
  });
  return best < std::numeric_limits<double>::max();
}

} // namespace

InfluenceRegion buildRegion(const MeshState& mesh, const std::vector<Eigen::Vector3d>& pos, int i,
                            int j, const Eigen::Vector3d& nij, double theta, double cos_fold) {
  InfluenceRegion r;
  r.pi = pos[i];
  r.pj = pos[j];
  r.nij = nij;
  r.cos_fold = cos_fold;
  const Eigen::Vector3d eij = (r.pj - r.pi).normalized();
  const double t = std::tan(theta);
  r.n1 = nij.cross(eij).normalized();                // eq. (1)
  r.n2 = ((r.n1 - t * eij).cross(nij)).normalized(); // eq. (2): norm(PjPi) = -eij
  r.n3 = (nij.cross(r.n1 + t * eij)).normalized();   // eq. (3)

  Eigen::Vector3d d;
  if (renewal(mesh, pos, i, j, r, r.n2, nij, d)) r.n2 = d.cross(nij).normalized(); // eq. (4)
  if (renewal(mesh, pos, j, i, r, r.n3, nij, d)) r.n3 = nij.cross(d).normalized(); // mirror
  return r;
}

} // namespace detail
} // namespace pcl_ipd
