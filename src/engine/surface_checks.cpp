// Checks of new triangles against the local surface: the kNN plane fits and the vertex fans.
#include "engine/grower.h"

#include "engine/energy.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace pcl_ipd {
namespace detail {

bool Grower::alongPlane(const Eigen::Vector3d& n, const Eigen::Vector3d& plane) const {
  return std::abs(n.dot(plane)) >= cos_surface_deviation_;
}

bool Grower::alongSurface(int a, int b, int c) const {
  const Eigen::Vector3d n = triangleNormal(a, b, c);
  for (int v : {a, b, c}) {
    const Eigen::Vector3d& s = cloud_.surface_normals[v];
    if (s.squaredNorm() > 0 && !alongPlane(n, s)) return false;
  }
  return true;
}

bool Grower::facesSensors(int a, int b, int c) const {
  double cosine = 0;
  return !cloud_.hasSensors() || !cloud_.sensorCosine(a, b, c, cosine) || cosine >= -kBackFace;
}

// Where a second sheet is near (a plate's rim), a triangle may cut across it: from one face to
// the other straight through the plate, with the rim's points left outside it. Seen along its
// normal, such a triangle covers free points that lie within half its size of its plane; a
// triangle along the surface leaves the points ahead of the front beside it.
bool Grower::coversFreePoints(int a, int b, int c) {
  const Eigen::Vector3d n = triangleNormal(a, b, c);
  double size = 0;
  const Triangle t = {a, b, c};
  for (int s = 0; s < 3; ++s) size = std::max(size, (pos_[t[(s + 1) % 3]] - pos_[t[s]]).norm());
  nextMark();
  for (int v : t) mark_[v] = mark_now_;
  for (int v : t) {
    const int* nb = cloud_.neighbours(v);
    for (int e = 0; e < cloud_.neighbourCount(v); ++e) {
      const int q = nb[e];
      if (mark_[q] == mark_now_) continue;
      mark_[q] = mark_now_;
      if (mesh_.kind(q) == VertexKind::Free &&
          depthOver(pos_[q], pos_[a], pos_[b], pos_[c], n, kCoverMargin) < kCoverDepth * size)
        return true;
    }
  }
  return false;
}

namespace {

// Corner of triangle (v, a, b) at v, its two rays projected into the tangent plane (u, w).
struct Corner {
  Eigen::Vector2d first, second;
};

double cross2(const Eigen::Vector2d& x, const Eigen::Vector2d& y) {
  return x.x() * y.y() - x.y() * y.x();
}

// False when the corner winds the other way round the tangent plane than the new triangle.
bool cornerOf(const Eigen::Vector3d& v, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
              const Eigen::Vector3d& u, const Eigen::Vector3d& w, Corner& c) {
  const Eigen::Vector3d da = a - v, db = b - v;
  c.first = {da.dot(u), da.dot(w)};
  c.second = {db.dot(u), db.dot(w)};
  return cross2(c.first, c.second) > 0;
}

// Sines below this count as parallel rays: corners sharing an edge only touch.
constexpr double kSlack = 1e-9;

// Compared squared, so that the hot fan test needs no square roots.
bool strictlyInside(const Eigen::Vector2d& d, const Corner& c) {
  const double a = cross2(c.first, d), b = cross2(d, c.second);
  const double d2 = d.squaredNorm() * kSlack * kSlack;
  return a > 0 && b > 0 && a * a > d2 * c.first.squaredNorm() &&
         b * b > d2 * c.second.squaredNorm();
}

bool sameRay(const Eigen::Vector2d& x, const Eigen::Vector2d& y) {
  const double c = cross2(x, y);
  return x.dot(y) > 0 && c * c <= kSlack * kSlack * x.squaredNorm() * y.squaredNorm();
}

// Two convex corners at the same apex overlap with positive area exactly when a ray of one lies
// strictly inside the other, or both start (or both end) on the same ray.
bool cornersOverlap(const Corner& x, const Corner& y) {
  return strictlyInside(y.first, x) || strictlyInside(y.second, x) || strictlyInside(x.first, y) ||
         strictlyInside(x.second, y) || sameRay(x.first, y.first) || sameRay(x.second, y.second);
}

} // namespace

Eigen::Vector3d Grower::planeNormal(int v) const {
  const Eigen::Vector3d& s = cloud_.surface_normals[v];
  if (s.squaredNorm() > 0) return s;
  const auto known = fitted_normals_.find(v);
  if (known != fitted_normals_.end()) return known->second;
  const PlaneFit fit = listPlane(cloud_, v);
  const Eigen::Vector3d n =
      fit.variation <= kCreaseVariation ? fit.normal : Eigen::Vector3d::Zero();
  fitted_normals_.emplace(v, n);
  return n;
}

// At a vertex whose neighbourhood is planar, the fan of triangles must stay a fan when seen
// along the surface normal: the new corner may neither overlap an existing one nor wind the
// other way. On a curved surface two such corners can avoid each other in 3D (one chord passes
// under the other), so the triangle test alone lets the fan wrap over itself.
// Where the neighbourhood is not planar but bends no more than a crease, the first pass judges
// the fan in its fitted plane all the same (Grower::firstPass).
bool Grower::fansStayFlat(int a, int b, int c) const {
  const Triangle t = {a, b, c};
  const Eigen::Vector3d nt = triangleNormal(a, b, c);
  for (int s = 0; s < 3; ++s) {
    const int v = t[s];
    if (mesh_.kind(v) == VertexKind::Free) continue;
    Eigen::Vector3d n = judge_rough_fans_ ? planeNormal(v) : cloud_.surface_normals[v];
    if (n.squaredNorm() == 0) continue;
    if (n.dot(nt) < 0) n = -n;
    const Eigen::Vector3d u = n.unitOrthogonal(), w = n.cross(u);
    Corner mine, other;
    if (!cornerOf(pos_[v], pos_[t[(s + 1) % 3]], pos_[t[(s + 2) % 3]], u, w, mine)) return false;
    bool ok = true;
    mesh_.forEachEdge(v, [&](int e, int to) {
      for (int side = 0; side < 2 && ok; ++side) {
        const int id = mesh_.edgeTriangle(e, side);
        if (id < 0) continue;
        const Triangle& o = mesh_.triangles()[id];
        const int k = o[0] == v ? 0 : (o[1] == v ? 1 : 2);
        // Each triangle is met through both of its edges at v; test it at the first only.
        if (o[(k + 1) % 3] != to) continue;
        if (!cornerOf(pos_[v], pos_[o[(k + 1) % 3]], pos_[o[(k + 2) % 3]], u, w, other) ||
            cornersOverlap(mine, other))
          ok = false;
      }
    });
    if (!ok) return false;
  }
  return true;
}

} // namespace detail
} // namespace pcl_ipd
