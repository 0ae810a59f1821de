#include "engine/energy.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_ipd {
namespace detail {

double seedEnergy(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& r) {
  const double pq = (q - p).squaredNorm(), pr = (r - p).squaredNorm(), qr = (r - q).squaredNorm();
  const double area = 0.5 * (q - p).cross(r - p).norm();
  if (!(area > 0)) return std::numeric_limits<double>::infinity();
  return (pq + pr + qr) * (pr + qr - pq) / area;
}

CandidateMeasure measureCandidate(const Eigen::Vector3d& pi, const Eigen::Vector3d& pj,
                                  const Eigen::Vector3d& pg, EnergyMode mode) {
  const Eigen::Vector3d eij = pj - pi, eig = pg - pi;
  const Eigen::Vector3d c = eij.cross(eig);
  const double ij = eij.squaredNorm(), ig = eig.squaredNorm(), jg = (pg - pj).squaredNorm();
  const double twice_area = c.norm();
  CandidateMeasure m{std::numeric_limits<double>::infinity(), 0.0, Eigen::Vector3d::Zero()};
  if (!(twice_area > 0)) return m;
  m.normal = c / twice_area;
  const double lo = std::min({ij, ig, jg});
  const double prod2 = lo == ij ? ig * jg : (lo == ig ? ij * jg : ij * ig);
  m.sin_min_angle = prod2 > 0 ? twice_area / std::sqrt(prod2) : 0.0;
  const double sum = ij + ig + jg;
  if (mode == EnergyMode::HalfAngle) {
    const double s = std::sqrt(ig) + std::sqrt(jg);
    m.energy = sum * (s * s - ij) / (0.5 * twice_area);
  } else {
    m.energy = sum * (ig + jg - ij) / (0.5 * twice_area);
  }
  return m;
}

double candidateEnergy(const Eigen::Vector3d& pi, const Eigen::Vector3d& pj,
                       const Eigen::Vector3d& pg, EnergyMode mode) {
  return measureCandidate(pi, pj, pg, mode).energy;
}

double sinMinAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double ab = (b - a).norm(), bc = (c - b).norm(), ca = (a - c).norm();
  const double twice_area = (b - a).cross(c - a).norm();
  // The smallest angle faces the shortest side; its sine is 2A over the other two sides.
  const double lo = std::min({ab, bc, ca});
  const double prod = lo == ab ? bc * ca : (lo == bc ? ab * ca : ab * bc);
  return prod > 0 ? twice_area / prod : 0.0;
}

} // namespace detail
} // namespace pcl_ipd
