#include "support/mesh_checker.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <limits>
#include <numeric>
#include <sstream>
#include <tuple>
#include <utility>

namespace pcl_ipd_test {
namespace {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

// Tolerance of the geometric predicates relative to the local edge length, so that the checker
// behaves the same for a mesh of size 1e-6 and one sitting at 1e5 from the origin.
constexpr double kRelTol = 1e-12;
// Far from the origin the coordinates themselves are quantised (ulp(1e5) ~ 1.5e-11), so exact
// coplanarity or touching of the input only holds up to a few ulps of the coordinate magnitude.
constexpr double kUlpTol = 8 * std::numeric_limits<double>::epsilon();
constexpr double kMaxAmplification = 1e3;
constexpr double kDegenerateArea = 1e-12; // relative to the longest edge squared
constexpr double kPi = 3.14159265358979323846;
const double kFoldCos = std::cos(150.0 * kPi / 180.0);

class UnionFind {
public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void unite(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

private:
  std::vector<std::size_t> parent_;
};

// ---------------------------------------------------------------------------------------------
// Geometric predicates. All take coordinates relative to a vertex of the pair; "touching within
// tolerance" counts as meeting.

// `len` bounds distances measured within a plane. Distances to a plane also carry the error of its
// normal, which the coordinate quantisation `quant` causes amplified by lever / triangle height.
// The amplification is capped so that slivers do not become "coplanar" with everything nearby.
struct Tol {
  double len, quant, lever;
  double plane(const Vec3 t[3]) const {
    const double longest =
        std::max({(t[1] - t[0]).norm(), (t[2] - t[1]).norm(), (t[0] - t[2]).norm()});
    const double height = (t[1] - t[0]).cross(t[2] - t[0]).norm() / longest;
    return len + quant * std::min(lever / height, kMaxAmplification);
  }
};

double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

struct PlaneFrame {
  Vec3 u, v;
  explicit PlaneFrame(const Vec3& n) : u(n.unitOrthogonal()), v(n.cross(u)) {}
  Vec2 operator()(const Vec3& p) const { return {p.dot(u), p.dot(v)}; }
};

double pointSegmentDistance2D(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

bool segmentsMeet2D(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2, double tol) {
  const double o1 = cross2(p2 - p1, q1 - p1), o2 = cross2(p2 - p1, q2 - p1);
  const double o3 = cross2(q2 - q1, p1 - q1), o4 = cross2(q2 - q1, p2 - q1);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
    return true;
  return std::min({pointSegmentDistance2D(q1, p1, p2), pointSegmentDistance2D(q2, p1, p2),
                   pointSegmentDistance2D(p1, q1, q2), pointSegmentDistance2D(p2, q1, q2)}) <= tol;
}

bool pointInTriangle2D(const Vec2& x, const Vec2 t[3], double tol) {
  const double orient = cross2(t[1] - t[0], t[2] - t[0]) >= 0 ? 1.0 : -1.0;
  for (int i = 0; i < 3; ++i) {
    const Vec2 e = t[(i + 1) % 3] - t[i];
    if (orient * cross2(e, x - t[i]) < -tol * e.norm()) return false;
  }
  return true;
}

bool trianglesOverlap2D(const Vec2 a[3], const Vec2 b[3], double tol) {
  for (int i = 0; i < 3; ++i)
    if (pointInTriangle2D(a[i], b, tol) || pointInTriangle2D(b[i], a, tol)) return true;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (segmentsMeet2D(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3], tol)) return true;
  return false;
}

Vec3 unitNormal(const Vec3 t[3]) {
  return (t[1] - t[0]).cross(t[2] - t[0]).normalized();
}

bool allWithin(const double d[3], double tol) {
  return std::abs(d[0]) <= tol && std::abs(d[1]) <= tol && std::abs(d[2]) <= tol;
}
bool oneSide(const double d[3], double tol) {
  return (d[0] > tol && d[1] > tol && d[2] > tol) || (d[0] < -tol && d[1] < -tol && d[2] < -tol);
}

bool segmentMeetsTriangle(const Vec3& p, const Vec3& q, const Vec3 t[3], const Vec3& n,
                          const Tol& tol) {
  const double dp = (p - t[0]).dot(n), dq = (q - t[0]).dot(n), tp = tol.plane(t);
  if ((dp > tp && dq > tp) || (dp < -tp && dq < -tp)) return false;
  if (std::abs(dp) <= tp && std::abs(dq) <= tp) {
    // The segment lies in the plane, so the crossing point is undefined: decide in 2D.
    const PlaneFrame f(n);
    const Vec2 t2[3] = {f(t[0]), f(t[1]), f(t[2])};
    const Vec2 p2 = f(p), q2 = f(q);
    if (pointInTriangle2D(p2, t2, tol.len) || pointInTriangle2D(q2, t2, tol.len)) return true;
    for (int i = 0; i < 3; ++i)
      if (segmentsMeet2D(p2, q2, t2[i], t2[(i + 1) % 3], tol.len)) return true;
    return false;
  }
  // dp != dq here, since equal values would have been on one side or both within tp.
  const Vec3 x = p + std::clamp(dp / (dp - dq), 0.0, 1.0) * (q - p);
  for (int i = 0; i < 3; ++i) {
    const Vec3 e = t[(i + 1) % 3] - t[i];
    if (e.cross(x - t[i]).dot(n) < -tol.len * e.norm()) return false;
  }
  return true;
}

bool disjointTrianglesMeet(const Vec3 a[3], const Vec3 b[3], const Tol& tol) {
  const Vec3 na = unitNormal(a), nb = unitNormal(b);
  const double ta = tol.plane(a), tb = tol.plane(b);
  double db[3], da[3];
  for (int i = 0; i < 3; ++i) {
    db[i] = (b[i] - a[0]).dot(na);
    da[i] = (a[i] - b[0]).dot(nb);
  }
  if (oneSide(db, ta) || oneSide(da, tb)) return false;
  if (allWithin(db, ta) || allWithin(da, tb)) {
    const PlaneFrame f(allWithin(db, ta) ? na : nb);
    const Vec2 a2[3] = {f(a[0]), f(a[1]), f(a[2])}, b2[3] = {f(b[0]), f(b[1]), f(b[2])};
    return trianglesOverlap2D(a2, b2, tol.len);
  }
  // Non-coplanar: the intersection is a segment whose ends lie on edges, so testing edges suffices.
  for (int i = 0; i < 3; ++i)
    if (segmentMeetsTriangle(a[i], a[(i + 1) % 3], b, nb, tol) ||
        segmentMeetsTriangle(b[i], b[(i + 1) % 3], a, na, tol))
      return true;
  return false;
}

// Is the ray through point r (origin = apex) inside the sector running counter-clockwise from the
// unit vector `from` to the unit vector `to` (angle < pi), allowing r to be tol outside?
bool rayInSector(const Vec2& r, const Vec2& from, const Vec2& to, double tol) {
  return cross2(from, r) >= -tol && cross2(r, to) >= -tol;
}

bool sectorsOverlap(const Vec2& a1, const Vec2& a2, const Vec2& b1, const Vec2& b2, double tol) {
  Vec2 ua1 = a1.normalized(), ua2 = a2.normalized(), ub1 = b1.normalized(), ub2 = b2.normalized();
  if (cross2(ua1, ua2) < 0) std::swap(ua1, ua2);
  if (cross2(ub1, ub2) < 0) std::swap(ub1, ub2);
  // Convex sectors overlap (or share a ray) iff a bounding ray of one lies in the other. The far
  // vertices themselves are tested so that the tolerance stays a length.
  return rayInSector(a1, ub1, ub2, tol) || rayInSector(a2, ub1, ub2, tol) ||
         rayInSector(b1, ua1, ua2, tol) || rayInSector(b2, ua1, ua2, tol);
}

// a[0] and b[0] are the shared vertex, at the origin.
bool vertexSharingTrianglesMeet(const Vec3 a[3], const Vec3 b[3], const Tol& tol) {
  const Vec3 na = unitNormal(a), nb = unitNormal(b);
  const double ta = tol.plane(a), tb = tol.plane(b);
  const bool b_in_a = std::abs(b[1].dot(na)) <= ta && std::abs(b[2].dot(na)) <= ta;
  const bool a_in_b = std::abs(a[1].dot(nb)) <= tb && std::abs(a[2].dot(nb)) <= tb;
  if (b_in_a || a_in_b) {
    const PlaneFrame f(b_in_a ? na : nb);
    return sectorsOverlap(f(a[1]), f(a[2]), f(b[1]), f(b[2]), tol.len);
  }
  // The planes meet in a line through the shared vertex, and each triangle covers a segment of it
  // from there to its opposite edge; the segments overlap iff one's end lies in the other triangle.
  // (Comparing the two ends' directions instead is fragile for nearly coplanar pairs.)
  return segmentMeetsTriangle(a[1], a[2], b, nb, tol) ||
         segmentMeetsTriangle(b[1], b[2], a, na, tol);
}

// Triangles (0, w, c1) and (0, w, c2) share the edge 0-w. If they are not coplanar their planes
// meet only along that edge; if they are, they overlap iff both apexes are on the same side.
bool edgeSharingTrianglesMeet(const Vec3& w, const Vec3& c1, const Vec3& c2, const Tol& tol) {
  const Vec3 t1[3] = {Vec3::Zero(), w, c1}, t2[3] = {Vec3::Zero(), w, c2};
  const Vec3 n1 = unitNormal(t1), n2 = unitNormal(t2);
  if (std::abs(c2.dot(n1)) > tol.plane(t1) && std::abs(c1.dot(n2)) > tol.plane(t2)) return false;
  return n1.dot(n2) > 0;
}

bool pairIntersects(const Points& pts, const std::array<int, 3>& s, const std::array<int, 3>& t,
                    const Tol& tol) {
  int shared = 0, si[3] = {0, 0, 0}, ti[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (s[a] == t[b]) si[shared] = a, ti[shared] = b, ++shared;
  if (shared >= 3) return false; // duplicates are reported separately
  const Vec3& origin = pts[s[si[0]]];
  auto rel = [&](int idx) -> Vec3 { return pts[idx] - origin; };
  if (shared == 0) {
    const Vec3 a[3] = {rel(s[0]), rel(s[1]), rel(s[2])}, b[3] = {rel(t[0]), rel(t[1]), rel(t[2])};
    return disjointTrianglesMeet(a, b, tol);
  }
  if (shared == 1) {
    const Vec3 a[3] = {Vec3::Zero(), rel(s[(si[0] + 1) % 3]), rel(s[(si[0] + 2) % 3])};
    const Vec3 b[3] = {Vec3::Zero(), rel(t[(ti[0] + 1) % 3]), rel(t[(ti[0] + 2) % 3])};
    return vertexSharingTrianglesMeet(a, b, tol);
  }
  return edgeSharingTrianglesMeet(rel(s[si[1]]), rel(s[3 - si[0] - si[1]]),
                                  rel(t[3 - ti[0] - ti[1]]), tol);
}

// ---------------------------------------------------------------------------------------------
// Broad phase: uniform grid over triangle boxes. A pair is tested only in the cell that holds the
// lower corner of the intersection of the two boxes, so each pair is tested exactly once.

std::size_t countIntersectingPairs(const Points& pts, const Triangles& tris,
                                   const std::vector<std::size_t>& ids) {
  const std::size_t m = ids.size();
  if (m < 2) return 0;
  std::vector<Vec3> lo(m), hi(m);
  std::vector<double> longest(m), quant(m), edges;
  edges.reserve(3 * m);
  for (std::size_t k = 0; k < m; ++k) {
    const auto& t = tris[ids[k]];
    for (int i = 0; i < 3; ++i) {
      edges.push_back((pts[t[(i + 1) % 3]] - pts[t[i]]).norm());
      longest[k] = std::max(longest[k], edges.back());
    }
    const double magnitude =
        std::max({pts[t[0]].cwiseAbs().maxCoeff(), pts[t[1]].cwiseAbs().maxCoeff(),
                  pts[t[2]].cwiseAbs().maxCoeff()});
    quant[k] = kUlpTol * magnitude;
    const double pad = kRelTol * longest[k] + quant[k];
    lo[k] = pts[t[0]].cwiseMin(pts[t[1]]).cwiseMin(pts[t[2]]).array() - pad;
    hi[k] = pts[t[0]].cwiseMax(pts[t[1]]).cwiseMax(pts[t[2]]).array() + pad;
  }
  std::nth_element(edges.begin(), edges.begin() + edges.size() / 2, edges.end());
  Vec3 origin = lo[0], top = hi[0];
  for (std::size_t k = 1; k < m; ++k) origin = origin.cwiseMin(lo[k]), top = top.cwiseMax(hi[k]);
  constexpr double kMaxCell = (1 << 21) - 1; // 21 bits per axis in the cell key
  const double h = std::max(2.0 * edges[edges.size() / 2], (top - origin).maxCoeff() / kMaxCell);
  auto cell = [&](const Vec3& p) -> Eigen::Array3d {
    return ((p - origin) / h).array().floor().max(0.0).min(kMaxCell);
  };
  auto key = [](const Eigen::Array3d& c) {
    return static_cast<std::uint64_t>(c.x()) | static_cast<std::uint64_t>(c.y()) << 21 |
           static_cast<std::uint64_t>(c.z()) << 42;
  };

  // Triangles much larger than the cells would flood the grid; they are tested against all others.
  constexpr double kMaxCellsPerTriangle = 4096;
  std::vector<std::pair<std::uint64_t, std::size_t>> entries;
  std::vector<std::size_t> big;
  for (std::size_t k = 0; k < m; ++k) {
    const Eigen::Array3d c0 = cell(lo[k]), c1 = cell(hi[k]);
    if ((c1 - c0 + 1).prod() > kMaxCellsPerTriangle) {
      big.push_back(k);
      continue;
    }
    for (double x = c0.x(); x <= c1.x(); ++x)
      for (double y = c0.y(); y <= c1.y(); ++y)
        for (double z = c0.z(); z <= c1.z(); ++z) entries.emplace_back(key({x, y, z}), k);
  }
  std::sort(entries.begin(), entries.end());

  auto overlap = [&](std::size_t i, std::size_t j) {
    return (lo[i].array() <= hi[j].array()).all() && (lo[j].array() <= hi[i].array()).all();
  };
  auto test = [&](std::size_t i, std::size_t j) {
    const double size = std::max(longest[i], longest[j]), q = std::max(quant[i], quant[j]);
    // The lever bounds the distance of tested points from a triangle's reference vertex.
    return pairIntersects(pts, tris[ids[i]], tris[ids[j]], {kRelTol * size + q, q, 4.0 * size});
  };
  std::size_t count = 0;
  for (std::size_t begin = 0, end; begin < entries.size(); begin = end) {
    end = begin;
    while (end < entries.size() && entries[end].first == entries[begin].first) ++end;
    for (std::size_t a = begin; a < end; ++a)
      for (std::size_t b = a + 1; b < end; ++b) {
        const std::size_t i = entries[a].second, j = entries[b].second;
        if (!overlap(i, j) || key(cell(lo[i].cwiseMax(lo[j]))) != entries[begin].first) continue;
        count += test(i, j);
      }
  }
  std::vector<char> is_big(m, 0);
  for (std::size_t k : big) is_big[k] = 1;
  for (std::size_t bi : big)
    for (std::size_t j = 0; j < m; ++j)
      if (j != bi && (!is_big[j] || j > bi) && overlap(bi, j)) count += test(bi, j);
  return count;
}

double minAngleDeg(const Vec3& a, const Vec3& b, const Vec3& c) {
  auto angle = [](const Vec3& u, const Vec3& v) { return std::atan2(u.cross(v).norm(), u.dot(v)); };
  const double m = std::min({angle(b - a, c - a), angle(c - b, a - b), angle(a - c, b - c)});
  return std::isfinite(m) ? m * 180.0 / kPi : 0.0;
}

} // namespace

bool MeshReport::isCleanManifold() const {
  return degenerate_triangles == 0 && duplicate_triangles == 0 && out_of_range_indices == 0 &&
         non_manifold_edges == 0 && non_manifold_vertices == 0 && inconsistent_edges == 0 &&
         self_intersecting_pairs == 0;
}

int MeshReport::genus() const {
  int g = 0;
  for (const int c : component_genus) g += c;
  return g;
}

std::string MeshReport::summary() const {
  std::ostringstream s;
  s << "V=" << vertices_used << " F=" << triangles << " components=" << components
    << " chi=" << euler_characteristic << " loops=" << boundary_loops << " genus=[";
  for (std::size_t i = 0; i < component_genus.size(); ++i)
    s << (i ? "," : "") << component_genus[i];
  s << "] degenerate=" << degenerate_triangles << " duplicate=" << duplicate_triangles
    << " out_of_range=" << out_of_range_indices << " nm_edges=" << non_manifold_edges
    << " nm_vertices=" << non_manifold_vertices << " inconsistent=" << inconsistent_edges
    << " boundary_edges=" << boundary_edges << " self_intersections=" << self_intersecting_pairs
    << " folded=" << folded_edges << std::fixed << std::setprecision(2)
    << " min_angle=" << min_angle_deg << "deg below10=" << 100.0 * share_below_10deg << "%"
    << (isCleanManifold() ? " [clean]" : " [NOT clean]");
  return s.str();
}

MeshReport checkMesh(const Points& pts, const Triangles& tris, bool check_intersections) {
  MeshReport r;
  r.triangles = tris.size();
  const long long np = static_cast<long long>(pts.size());
  std::vector<std::size_t> valid, geometric; // topologically / geometrically usable triangles
  std::size_t in_range = 0, below10 = 0;
  r.min_angle_deg = 180.0;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const auto& t = tris[i];
    int bad = 0;
    for (int v : t) bad += (v < 0 || v >= np);
    r.out_of_range_indices += bad;
    if (bad) continue;
    ++in_range;
    const Vec3 &a = pts[t[0]], &b = pts[t[1]], &c = pts[t[2]];
    const bool repeated = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
    const double longest2 =
        std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const bool finite = a.allFinite() && b.allFinite() && c.allFinite();
    const bool degenerate =
        repeated || !finite || !(area >= kDegenerateArea * longest2) || longest2 == 0;
    const double angle = degenerate ? 0.0 : minAngleDeg(a, b, c);
    r.min_angle_deg = std::min(r.min_angle_deg, angle);
    below10 += angle < 10.0;
    r.degenerate_triangles += degenerate;
    if (!repeated) valid.push_back(i);
    if (!degenerate) geometric.push_back(i);
  }
  if (in_range == 0) r.min_angle_deg = 0.0;
  r.share_below_10deg = in_range ? static_cast<double>(below10) / in_range : 0.0;

  std::vector<std::array<int, 3>> keys;
  for (std::size_t i : valid) {
    keys.push_back(tris[i]);
    std::sort(keys.back().begin(), keys.back().end());
  }
  std::sort(keys.begin(), keys.end());
  for (std::size_t k = 1; k < keys.size(); ++k) r.duplicate_triangles += keys[k] == keys[k - 1];

  // Edges, as (lo, hi, face, forward) sorted so that the uses of one edge are adjacent.
  const std::size_t nf = valid.size();
  struct Use {
    int lo, hi;
    std::size_t face;
    bool forward;
    bool operator<(const Use& o) const {
      return std::tie(lo, hi, face) < std::tie(o.lo, o.hi, o.face);
    }
  };
  std::vector<Use> uses;
  uses.reserve(3 * nf);
  for (std::size_t f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i) {
      const int a = tris[valid[f]][i], b = tris[valid[f]][(i + 1) % 3];
      uses.push_back({std::min(a, b), std::max(a, b), f, a < b});
    }
  std::sort(uses.begin(), uses.end());
  UnionFind faces(nf);
  std::vector<std::pair<std::size_t, std::size_t>> edge_groups; // [begin, end) into uses
  for (std::size_t begin = 0, end; begin < uses.size(); begin = end) {
    end = begin;
    std::size_t forward = 0;
    for (; end < uses.size() && uses[end].lo == uses[begin].lo && uses[end].hi == uses[begin].hi;
         ++end) {
      forward += uses[end].forward;
      faces.unite(uses[begin].face, uses[end].face);
    }
    const std::size_t n = end - begin;
    edge_groups.emplace_back(begin, end);
    r.boundary_edges += n == 1;
    r.non_manifold_edges += n > 2;
    r.inconsistent_edges += forward >= 2 || n - forward >= 2;
    if (n == 2 && forward == 1) {
      const auto &t1 = tris[valid[uses[begin].face]], &t2 = tris[valid[uses[begin + 1].face]];
      const Vec3 n1 = (pts[t1[1]] - pts[t1[0]]).cross(pts[t1[2]] - pts[t1[0]]);
      const Vec3 n2 = (pts[t2[1]] - pts[t2[0]]).cross(pts[t2[2]] - pts[t2[0]]);
      const double denom = n1.norm() * n2.norm();
      r.folded_edges += denom > 0 && n1.dot(n2) < kFoldCos * denom;
    }
  }

  // Components, numbered in order of first appearance so the output is deterministic.
  std::vector<std::size_t> comp(nf), root_id(nf, SIZE_MAX);
  for (std::size_t f = 0; f < nf; ++f) {
    std::size_t& id = root_id[faces.find(f)];
    if (id == SIZE_MAX) id = r.components++;
    comp[f] = id;
  }
  std::vector<long> cv(r.components, 0), ce(r.components, 0), cf(r.components, 0);
  for (std::size_t f = 0; f < nf; ++f) ++cf[comp[f]];
  for (const auto& g : edge_groups) ++ce[comp[uses[g.first].face]];

  // Vertex fans: the faces around v are linked when they share an edge (v, w), i.e. the same w.
  std::vector<std::size_t> offset(pts.size() + 1, 0);
  for (std::size_t f : valid)
    for (int v : tris[f]) ++offset[v + 1];
  std::partial_sum(offset.begin(), offset.end(), offset.begin());
  std::vector<std::size_t> around(offset.back()), fill(offset.begin(), offset.end() - 1);
  for (std::size_t f = 0; f < nf; ++f)
    for (int v : tris[valid[f]]) around[fill[v]++] = f;
  std::vector<std::pair<int, std::size_t>> links;
  std::vector<std::size_t> comps_here;
  for (std::size_t v = 0; v < pts.size(); ++v) {
    const std::size_t deg = offset[v + 1] - offset[v];
    if (deg == 0) continue;
    ++r.vertices_used;
    links.clear();
    comps_here.clear();
    for (std::size_t k = 0; k < deg; ++k) {
      const std::size_t f = around[offset[v] + k];
      comps_here.push_back(comp[f]);
      for (int w : tris[valid[f]])
        if (w != static_cast<int>(v)) links.emplace_back(w, k);
    }
    std::sort(links.begin(), links.end());
    UnionFind fan(deg);
    for (std::size_t k = 1; k < links.size(); ++k)
      if (links[k].first == links[k - 1].first) fan.unite(links[k].second, links[k - 1].second);
    std::size_t fans = 0;
    for (std::size_t k = 0; k < deg; ++k) fans += fan.find(k) == k;
    r.non_manifold_vertices += fans > 1;
    std::sort(comps_here.begin(), comps_here.end());
    comps_here.erase(std::unique(comps_here.begin(), comps_here.end()), comps_here.end());
    for (std::size_t c : comps_here) ++cv[c];
  }

  // Boundary loops as the cycle rank E - V + C of each component's boundary-edge graph: it needs
  // no walking, so vertices with more than two boundary edges cannot trap it.
  std::vector<std::pair<std::size_t, int>> nodes; // (component, vertex)
  std::vector<std::size_t> boundary;              // index into uses
  for (const auto& g : edge_groups)
    if (g.second - g.first == 1) {
      const Use& u = uses[g.first];
      boundary.push_back(g.first);
      nodes.emplace_back(comp[u.face], u.lo);
      nodes.emplace_back(comp[u.face], u.hi);
    }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  auto node = [&](std::size_t c, int v) {
    return static_cast<std::size_t>(
        std::lower_bound(nodes.begin(), nodes.end(), std::make_pair(c, v)) - nodes.begin());
  };
  UnionFind bgraph(nodes.size());
  std::vector<long> loops(r.components, 0);
  for (std::size_t b : boundary) {
    const std::size_t c = comp[uses[b].face];
    bgraph.unite(node(c, uses[b].lo), node(c, uses[b].hi));
    ++loops[c];
  }
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    --loops[nodes[k].first];
    loops[nodes[k].first] += bgraph.find(k) == k;
  }

  for (std::size_t c = 0; c < r.components; ++c) {
    const long chi = cv[c] - ce[c] + cf[c];
    r.component_euler.push_back(chi);
    r.component_boundary_loops.push_back(static_cast<std::size_t>(loops[c]));
    r.component_genus.push_back(static_cast<int>((2 - chi - loops[c]) / 2));
    r.boundary_loops += static_cast<std::size_t>(loops[c]);
  }
  r.euler_characteristic = static_cast<long>(r.vertices_used) -
                           static_cast<long>(edge_groups.size()) + static_cast<long>(nf);
  if (check_intersections) r.self_intersecting_pairs = countIntersectingPairs(pts, tris, geometric);
  return r;
}

double outwardFraction(const Points& pts, const Triangles& tris,
                       const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& outward) {
  std::size_t considered = 0, along = 0;
  const long long np = static_cast<long long>(pts.size());
  for (const auto& t : tris) {
    if (std::any_of(t.begin(), t.end(), [np](int v) { return v < 0 || v >= np; })) continue;
    ++considered;
    const Vec3 &a = pts[t[0]], &b = pts[t[1]], &c = pts[t[2]];
    along += (b - a).cross(c - a).dot(outward((a + b + c) / 3.0)) > 0;
  }
  return considered ? static_cast<double>(along) / considered : 0.0;
}

} // namespace pcl_ipd_test
