#include "engine/integrity.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_ipd {
namespace detail {
namespace {

using Vec = Eigen::Vector3d;

// Relative tolerance of every predicate below: distances are compared with kTol times the
// size of the configuration, never with an absolute number.
constexpr double kTol = 1e-9;
// Edge planes separate two triangles only by this many times the tolerance.
constexpr double kSeparationMargin = 16;
// Triangles within 45 degrees of parallel count as stacked when they overlap along the normal.
constexpr double kStackCos = 0.7071067811865476;

double scaleOf(const IndexedTriangle& t, const IndexedTriangle& u) {
  double s = 0;
  for (int a = 0; a < 3; ++a) {
    s = std::max(s, (t.p[a] - t.p[(a + 1) % 3]).squaredNorm());
    s = std::max(s, (u.p[a] - u.p[(a + 1) % 3]).squaredNorm());
  }
  return std::sqrt(s);
}

// 2D helpers on the plane's two dominant axes.
struct Plane2D {
  int ax, ay;
  explicit Plane2D(const Vec& n) {
    const Vec a = n.cwiseAbs();
    const int drop = a.x() >= a.y() ? (a.x() >= a.z() ? 0 : 2) : (a.y() >= a.z() ? 1 : 2);
    ax = (drop + 1) % 3;
    ay = (drop + 2) % 3;
  }
  double orient(const Vec& a, const Vec& b, const Vec& c) const {
    return (b[ax] - a[ax]) * (c[ay] - a[ay]) - (b[ay] - a[ay]) * (c[ax] - a[ax]);
  }
};

// Closed segments pq and ab (coplanar) share a point; `tol` is a length.
bool segmentsMeet2D(const Plane2D& pl, const Vec& p, const Vec& q, const Vec& a, const Vec& b,
                    double tol) {
  const double lpq = std::max((q - p).norm(), tol), lab = std::max((b - a).norm(), tol);
  const double o1 = pl.orient(a, b, p) / lab, o2 = pl.orient(a, b, q) / lab;
  const double o3 = pl.orient(p, q, a) / lpq, o4 = pl.orient(p, q, b) / lpq;
  const bool straddle1 = (o1 <= tol && o2 >= -tol) || (o1 >= -tol && o2 <= tol);
  const bool straddle2 = (o3 <= tol && o4 >= -tol) || (o3 >= -tol && o4 <= tol);
  if (!straddle1 || !straddle2) return false;
  if (std::abs(o1) <= tol && std::abs(o2) <= tol) {
    // Collinear: overlap of the projections on the common line.
    const Vec d = (q - p) / lpq;
    const double s0 = 0, s1 = (q - p).dot(d), t0 = (a - p).dot(d), t1 = (b - p).dot(d);
    return std::max(std::min(s0, s1), std::min(t0, t1)) <=
           std::min(std::max(s0, s1), std::max(t0, t1)) + tol;
  }
  return true;
}

// x inside closed triangle abc, all in the plane with unit normal n.
bool pointInTriangle(const Vec& x, const Vec& a, const Vec& b, const Vec& c, const Vec& n,
                     double tol) {
  const Vec* v[3] = {&a, &b, &c};
  for (int e = 0; e < 3; ++e) {
    const Vec& s = *v[e];
    const Vec& t = *v[(e + 1) % 3];
    const double len = (t - s).norm();
    if ((t - s).cross(x - s).dot(n) < -tol * len) return false;
  }
  return true;
}

// Closed segment pq meets closed triangle abc.
bool segmentMeetsTriangle(const Vec& p, const Vec& q, const Vec& a, const Vec& b, const Vec& c,
                          double tol) {
  const Vec n = (b - a).cross(c - a).normalized();
  const double dp = n.dot(p - a), dq = n.dot(q - a);
  if ((dp > tol && dq > tol) || (dp < -tol && dq < -tol)) return false;
  if (std::abs(dp) <= tol && std::abs(dq) <= tol) {
    const Plane2D pl(n);
    if (pointInTriangle(p, a, b, c, n, tol) || pointInTriangle(q, a, b, c, n, tol)) return true;
    return segmentsMeet2D(pl, p, q, a, b, tol) || segmentsMeet2D(pl, p, q, b, c, tol) ||
           segmentsMeet2D(pl, p, q, c, a, tol);
  }
  Vec x;
  if (std::abs(dp) <= tol)
    x = p;
  else if (std::abs(dq) <= tol)
    x = q;
  else
    x = p + (q - p) * (dp / (dp - dq));
  return pointInTriangle(x, a, b, c, n, tol);
}

// Direction v->x, with x (nearly) in the plane of triangle (v, u1, u2), points into that
// triangle's corner at v (boundary rays included).
bool rayInCorner(const Vec& v, const Vec& x, const Vec& u1, const Vec& u2, double tol) {
  const Vec n = (u1 - v).cross(u2 - v).normalized();
  if (std::abs(n.dot(x - v)) > tol) return false;
  const Vec d = x - v, e1 = u1 - v, e2 = u2 - v;
  const double ld = d.norm();
  // Angular tolerance: the sine of the angle between the rays, scaled like `tol`.
  const double ang = tol / std::max(ld, tol);
  return e1.cross(d).dot(n) >= -ang * e1.norm() * ld && d.cross(e2).dot(n) >= -ang * e2.norm() * ld;
}

// The vertices of `b` other than those listed in `skip` lie on one side of a's plane, each
// farther than `tol` from it.
bool strictlyOneSide(const Vec a[3], const Vec b[3], const int skip[3], int skipped, double tol) {
  const Vec n = (a[1] - a[0]).cross(a[2] - a[0]);
  const double len = n.norm();
  if (!(len > 0)) return false;
  int above = 0, below = 0;
  for (int v = 0; v < 3; ++v) {
    bool listed = false;
    for (int s = 0; s < skipped; ++s) listed = listed || skip[s] == v;
    if (listed) continue;
    const double d = n.dot(b[v] - a[0]) / len;
    if (d > tol)
      ++above;
    else if (d < -tol)
      ++below;
    else
      return false;
  }
  return above == 0 || below == 0;
}

// The plane through an edge of triangle `a`, square to it, has `a` on one side and the vertices
// of `b` farther than `margin` on the other: they can meet only in what they share, which must
// then be that edge's ends. Coplanar neighbours (a flat face, every triangle in one plane) fail
// the plane test above; this settles them without the exact edge tests.
bool edgeSeparates(const Vec a[3], const Vec b[3], const int a_shared[3], const int b_shared[3],
                   int shared, double margin) {
  const Vec n = (a[1] - a[0]).cross(a[2] - a[0]);
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    bool on_edge = true;
    for (int s = 0; s < shared; ++s) on_edge = on_edge && a_shared[s] != k;
    if (!on_edge) continue;
    const Vec m = n.cross(a[j] - a[i]); // towards a[k] for a counter-clockwise a
    const double len = m.norm(), inner = m.dot(a[k] - a[i]);
    if (!(len > 0) || inner == 0) continue;
    const double out = inner > 0 ? -1.0 : 1.0;
    bool apart = true;
    for (int v = 0; v < 3 && apart; ++v) {
      bool listed = false;
      for (int s = 0; s < shared; ++s) listed = listed || b_shared[s] == v;
      apart = listed || out * m.dot(b[v] - a[i]) > margin * len;
    }
    if (apart) return true;
  }
  return false;
}

} // namespace

bool trianglesConflict(const IndexedTriangle& t, const IndexedTriangle& u) {
  int shared = 0, ts[3], us[3]; // positions of shared vertices
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (t.id[a] == u.id[b]) {
        ts[shared] = a;
        us[shared] = b;
        ++shared;
      }
  const double tol = kTol * scaleOf(t, u);
  // Work relative to one vertex so that far-away clouds keep their precision.
  const Vec o = t.p[0];
  Vec tp[3], up[3];
  for (int a = 0; a < 3; ++a) {
    tp[a] = t.p[a] - o;
    up[a] = u.p[a] - o;
  }

  if (shared >= 3) return true;
  // Separating planes: when the unshared vertices of one triangle all lie clearly on one side of
  // the other's plane, the two can meet only in what they share. On curved or noisy surfaces
  // this settles almost every neighbour pair before the exact edge tests below.
  if (strictlyOneSide(tp, up, us, shared, tol) || strictlyOneSide(up, tp, ts, shared, tol))
    return false;
  // Beyond the margin the triangles are apart, whatever the exact tests' tolerance (which errs
  // towards meeting: near-collinear edges within it count as crossing); within it they decide.
  if (shared < 2 && (edgeSeparates(tp, up, ts, us, shared, kSeparationMargin * tol) ||
                     edgeSeparates(up, tp, us, ts, shared, kSeparationMargin * tol)))
    return false;
  if (shared == 2) {
    // Planes through a common edge meet only there unless they coincide and fold over.
    const int tc = 3 - ts[0] - ts[1], uc = 3 - us[0] - us[1];
    const Vec& x = tp[ts[0]];
    const Vec& y = tp[ts[1]];
    const Vec nu = (up[1] - up[0]).cross(up[2] - up[0]).normalized();
    if (std::abs(nu.dot(tp[tc] - x)) > tol) return false;
    const double side_t = (y - x).cross(tp[tc] - x).dot(nu);
    const double side_u = (y - x).cross(up[uc] - x).dot(nu);
    return side_t * side_u >= 0;
  }
  if (shared == 1) {
    const int a = ts[0], b = us[0];
    const Vec& v = tp[a];
    const Vec &t1 = tp[(a + 1) % 3], &t2 = tp[(a + 2) % 3];
    const Vec &u1 = up[(b + 1) % 3], &u2 = up[(b + 2) % 3];
    return segmentMeetsTriangle(t1, t2, v, u1, u2, tol) ||
           segmentMeetsTriangle(u1, u2, v, t1, t2, tol) || rayInCorner(v, t1, u1, u2, tol) ||
           rayInCorner(v, t2, u1, u2, tol) || rayInCorner(v, u1, t1, t2, tol) ||
           rayInCorner(v, u2, t1, t2, tol);
  }
  for (int e = 0; e < 3; ++e) {
    if (segmentMeetsTriangle(tp[e], tp[(e + 1) % 3], up[0], up[1], up[2], tol)) return true;
    if (segmentMeetsTriangle(up[e], up[(e + 1) % 3], tp[0], tp[1], tp[2], tol)) return true;
  }
  return false;
}

bool foldAllowed(const Vec& s, const Vec& t, const Vec& n, const Vec& x, double cos_max) {
  const double len = (t - s).norm();
  const Vec e = (t - s) / len, d = x - s;
  // In the plane across the edge: `ahead` along the old triangle's outward direction from the
  // edge, `up` along its normal. The new triangle's normal turns by atan2(|up|, ahead).
  const double ahead = n.cross(e).dot(d), up = n.dot(d);
  // A margin, so that a fold right at the limit is not decided by rounding.
  return ahead - cos_max * std::sqrt(ahead * ahead + up * up) > 1e-6 * len;
}

namespace {

// Strict overlap of two triangles in a plane (separating-axis test on their six edge normals):
// triangles that only touch along an edge or at a vertex do not overlap.
bool overlap2D(const Eigen::Vector2d t[3], const Eigen::Vector2d u[3], double tol) {
  const Eigen::Vector2d* sets[2] = {t, u};
  for (const Eigen::Vector2d* s : sets)
    for (int e = 0; e < 3; ++e) {
      const Eigen::Vector2d d = s[(e + 1) % 3] - s[e];
      const Eigen::Vector2d axis(-d.y(), d.x());
      double lo_t = 1e300, hi_t = -1e300, lo_u = 1e300, hi_u = -1e300;
      for (int k = 0; k < 3; ++k) {
        lo_t = std::min(lo_t, axis.dot(t[k]));
        hi_t = std::max(hi_t, axis.dot(t[k]));
        lo_u = std::min(lo_u, axis.dot(u[k]));
        hi_u = std::max(hi_u, axis.dot(u[k]));
      }
      const double slack = tol * axis.norm();
      if (hi_t <= lo_u + slack || hi_u <= lo_t + slack) return false;
    }
  return true;
}

} // namespace

bool IntegrityChecker::clear(int a, int b, int c, const IndexedTriangle* extra,
                             double sheet_depth) {
  const IndexedTriangle t = make(a, b, c);
  if (extra && trianglesConflict(t, *extra)) return false;
  const Vec n = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).normalized();
  const Vec u = n.unitOrthogonal(), w = n.cross(u);
  double size = 0;
  for (int s = 0; s < 3; ++s) size = std::max(size, (t.p[s] - t.p[(s + 1) % 3]).norm());
  // Lying over the mesh is judged against triangles within half the new one's size of its
  // plane; meeting it, against those whose boxes touch its own (with a rounding margin).
  const double reach = 0.5 * size;
  const Vec lo = t.p[0].cwiseMin(t.p[1]).cwiseMin(t.p[2]);
  const Vec hi = t.p[0].cwiseMax(t.p[1]).cwiseMax(t.p[2]);
  const Vec pad = Vec::Constant(kTol * 10 * ((hi - lo).norm() + 1e-300));
  const Vec meet_lo = lo - pad, meet_hi = hi + pad;
  // A triangle overlapping this one along n, all within `reach` of its plane, has a point in
  // the prism swept by this one along +-reach n, whose box is this one's widened by reach |n|.
  const double depth = std::max(reach, sheet_depth);
  const Vec sweep = depth * n.cwiseAbs() + pad;
  grid_.query(lo - sweep, hi + sweep, ids_);
  Eigen::Vector2d pt[3], pu[3];
  for (int s = 0; s < 3; ++s) pt[s] = {(t.p[s] - t.p[0]).dot(u), (t.p[s] - t.p[0]).dot(w)};
  for (int id : ids_) {
    if (!mesh_.alive(id)) continue;
    const Triangle& o = mesh_.triangles()[id];
    const Vec* q[3] = {&pos_[o[0]], &pos_[o[1]], &pos_[o[2]]};
    double height = 0;
    for (int s = 0; s < 3; ++s) height = std::max(height, std::abs((*q[s] - t.p[0]).dot(n)));
    // Only a nearly parallel (or antiparallel) neighbour can stack: across a crease the faces
    // of the other side project onto this triangle too, and are no fold.
    // Farther off, within the gap to a second sheet, only a neighbour facing the same way is a
    // fold: two sheets of one surface face apart (a plate) or towards each other (a room's
    // walls), never the same way, unless the mesh has stepped from one to the other.
    if (height < depth) {
      const double facing = mesh_.normal(id).dot(n);
      const bool stacks = (height < reach && std::abs(facing) >= kStackCos) || facing >= kStackCos;
      if (stacks) {
        for (int s = 0; s < 3; ++s) {
          const Vec d = *q[s] - t.p[0];
          pu[s] = {d.dot(u), d.dot(w)};
        }
        if (overlap2D(pt, pu, 1e-6 * size)) return false;
      }
    }
    const Vec olo = q[0]->cwiseMin(*q[1]).cwiseMin(*q[2]);
    const Vec ohi = q[0]->cwiseMax(*q[1]).cwiseMax(*q[2]);
    const bool boxes_meet =
        (olo.array() <= meet_hi.array()).all() && (ohi.array() >= meet_lo.array()).all();
    if (boxes_meet && trianglesConflict(t, make(o[0], o[1], o[2]))) return false;
  }
  return true;
}

bool edgeWeights(const Vec& q, const Vec& a, const Vec& b, const Vec& c, const Vec& n,
                 Vec& weights) {
  const double area = (b - a).cross(c - a).dot(n);
  if (!(area > 0)) return false;
  // The weight of the corner opposite an edge is the signed area q makes with that edge.
  const Vec* corner[3] = {&a, &b, &c};
  for (int s = 0; s < 3; ++s) {
    const Vec& u = *corner[s];
    const Vec& v = *corner[(s + 1) % 3];
    weights[s] = (v - u).cross(q - u).dot(n) / area;
  }
  return true;
}

double depthOver(const Vec& q, const Vec& a, const Vec& b, const Vec& c, const Vec& n,
                 double margin) {
  Vec weights;
  if (!edgeWeights(q, a, b, c, n, weights) || !(weights.minCoeff() > margin))
    return std::numeric_limits<double>::infinity();
  return std::abs((q - a).dot(n));
}

IndexedTriangle IntegrityChecker::make(int a, int b, int c) const {
  IndexedTriangle t;
  const int ids[3] = {a, b, c};
  for (int s = 0; s < 3; ++s) {
    t.id[s] = ids[s];
    t.p[s] = pos_[ids[s]];
  }
  return t;
}

bool IntegrityChecker::fits(int a, int b, int c, int skip) {
  const IndexedTriangle t = make(a, b, c);
  const Vec lo = t.p[0].cwiseMin(t.p[1]).cwiseMin(t.p[2]);
  const Vec hi = t.p[0].cwiseMax(t.p[1]).cwiseMax(t.p[2]);
  const Vec pad = Vec::Constant(kTol * 10 * ((hi - lo).norm() + 1e-300));
  grid_.query(lo - pad, hi + pad, ids_);
  for (int id : ids_) {
    if (id == skip || !mesh_.alive(id)) continue;
    const Triangle& tri = mesh_.triangles()[id];
    if (trianglesConflict(t, make(tri[0], tri[1], tri[2]))) return false;
  }
  return true;
}

} // namespace detail
} // namespace pcl_ipd
