// Triangles on the cells of a pixel grid (docs/algorithm.md §10). On a grid every edge has at
// most one cell on each side, so the mesh is edge-manifold and consistently oriented by
// construction; what it can lack is vertex-manifoldness, where cells round a pixel are missing
// on two sides (two fans touching at a point), which dropPinches() removes.
#include "engine/grid_mesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>

namespace pcl_ipd {
namespace detail {

GridTriangleRule::GridTriangleRule(const Parameters& params, int lattice_sign, double range_scale)
    : range_scale_(range_scale), cos_view_(std::cos(params.min_view_angle)),
      jump_(params.max_depth_jump), max_edge_(params.max_edge_length),
      limit_edges_(params.max_edge_length[0] > 0 || params.max_edge_length[1] > 0 ||
                   params.max_edge_length[2] > 0),
      sin2_min_angle_(std::pow(std::sin(params.min_triangle_angle), 2)), sign_(lattice_sign) {}

// Squared throughout: a frame has over a million edges to test, at camera rate.
bool GridTriangleRule::edgeAdmitted(const Eigen::Vector3d& p, const Eigen::Vector3d& q) const {
  const Eigen::Vector3d e = q - p;
  const Eigen::Vector3d ray = p + q; // twice the midpoint: only its direction counts
  const double e2 = e.squaredNorm();
  const double r2 = std::min(p.squaredNorm(), q.squaredNorm());
  const double along = e.dot(ray);
  // A long edge along the ray joins a foreground point to the background it hides.
  if (!(along * along <= cos_view_ * cos_view_ * e2 * ray.squaredNorm()) &&
      !(e2 <= jump_ * jump_ * r2))
    return false;
  if (!limit_edges_) return e2 > 0;
  // The limit is in the input's units; the points are in units of range_scale_.
  const double r = std::sqrt(r2) * range_scale_;
  const double limit = max_edge_[0] + r * (max_edge_[1] + r * max_edge_[2]);
  return e2 > 0 && std::sqrt(e2) * range_scale_ <= limit;
}

bool GridTriangleRule::shapeAdmitted(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                     const Eigen::Vector3d& r) const {
  const Eigen::Vector3d pq = q - p, pr = r - p, qr = r - q;
  const double a = pq.squaredNorm(), b = pr.squaredNorm(), c = qr.squaredNorm();
  const double longest = std::max(a, std::max(b, c));
  if (!(longest > 0)) return false;
  const Eigen::Vector3d n = pq.cross(pr);
  // det(p, q, r), from edge vectors so that a small triangle far from the sensor keeps its sign;
  // folded over or edge-on as seen from the sensor (to within rounding) is out.
  const double det = p.dot(n);
  if (!(det * sign_ > 0) || !(det * det > kEdgeOn * p.squaredNorm() * n.squaredNorm()))
    return false;
  // The smallest angle lies between the two longest edges: sin^2 = |n|^2 / (l1^2 l2^2), and
  // l1^2 l2^2 is the product of all three over the shortest; each over the longest, so that
  // nothing overflows.
  const double inv = 1.0 / longest;
  const double na = a * inv, nb = b * inv, nc = c * inv;
  return n.squaredNorm() * inv * inv * std::min(na, std::min(nb, nc)) >=
         sin2_min_angle_ * na * nb * nc;
}

GridMesh::GridMesh(int width, int height)
    : w_(width), h_(height),
      bits_(static_cast<std::size_t>(std::max(0, width - 1)) * std::max(0, height - 1), 0) {}

std::array<int, 3> GridMesh::corners(int cell, int which) const {
  const int u = cell % (w_ - 1), v = cell / (w_ - 1);
  const int a = v * w_ + u, b = a + 1, c = a + w_, d = c + 1;
  if (splitAD(cell)) return which == 0 ? std::array<int, 3>{a, b, d} : std::array<int, 3>{a, d, c};
  return which == 0 ? std::array<int, 3>{a, b, c} : std::array<int, 3>{b, d, c};
}

void GridMesh::setCell(int cell, bool split_ad, bool first, bool second) {
  bits_[cell] =
      static_cast<std::uint8_t>((split_ad ? 0 : kSplitBC) | (first ? 1 : 0) | (second ? 2 : 0));
}

int GridMesh::incident(int p, std::array<Incident, 8>& list) const {
  const int x = p % w_, y = p / w_;
  int count = 0;
  for (int v = std::max(0, y - 1); v <= std::min(y, h_ - 2); ++v)
    for (int u = std::max(0, x - 1); u <= std::min(x, w_ - 2); ++u) {
      const int cell = cellAt(u, v);
      const std::uint8_t bits = bits_[cell];
      if (!(bits & 3)) continue;
      const int a = v * w_ + u, b = a + 1, c = a + w_, d = c + 1;
      const bool ad = !(bits & kSplitBC);
      for (int which = 0; which < 2; ++which) {
        if (!((bits >> which) & 1)) continue;
        const std::array<int, 3> t =
            ad ? (which == 0 ? std::array<int, 3>{a, b, d} : std::array<int, 3>{a, d, c})
               : (which == 0 ? std::array<int, 3>{a, b, c} : std::array<int, 3>{b, d, c});
        for (int k = 0; k < 3; ++k)
          if (t[k] == p) list[count++] = {cell, which, t[(k + 1) % 3], t[(k + 2) % 3]};
      }
    }
  return count;
}

int GridMesh::fans(const std::array<Incident, 8>& list, int count, std::array<int, 8>& fan) {
  std::iota(fan.begin(), fan.begin() + count, 0);
  const auto root = [&](int i) {
    while (fan[i] != i) i = fan[i];
    return i;
  };
  for (int i = 0; i < count; ++i)
    for (int j = 0; j < count; ++j)
      if (i != j && list[i].in == list[j].out) fan[root(j)] = root(i);
  int roots = 0;
  for (int i = 0; i < count; ++i) {
    fan[i] = root(i);
    if (fan[i] == i) ++roots;
  }
  return roots;
}

std::size_t GridMesh::dropPinches() {
  const int n = w_ * h_;
  // First the pinches there are, found in parallel (a pixel whose cells are all whole has one
  // closed fan); then, in order, each of them and whatever dropping triangles pinches anew.
  std::vector<char> queued(n, 0);
#ifdef _OPENMP
#pragma omp parallel for schedule(static)
#endif
  for (int p = 0; p < n; ++p) {
    if (inside(p % w_, p / w_)) continue;
    std::array<Incident, 8> list;
    std::array<int, 8> fan;
    const int count = incident(p, list);
    queued[p] = count >= 2 && fans(list, count, fan) >= 2;
  }
  std::deque<int> work;
  for (int p = 0; p < n; ++p)
    if (queued[p]) work.push_back(p);
  std::size_t dropped = 0;
  std::array<Incident, 8> list;
  std::array<int, 8> fan;
  while (!work.empty()) {
    const int p = work.front();
    work.pop_front();
    queued[p] = 0;
    const int count = incident(p, list);
    if (count < 2 || fans(list, count, fan) < 2) continue;
    // The largest fan stays (the first of the largest, in incident() order).
    std::array<int, 8> size{};
    for (int i = 0; i < count; ++i) ++size[fan[i]];
    int keep = fan[0];
    for (int i = 0; i < count; ++i)
      if (size[fan[i]] > size[keep]) keep = fan[i];
    for (int i = 0; i < count; ++i) {
      if (fan[i] == keep) continue;
      for (const int c : corners(list[i].cell, list[i].which))
        if (!queued[c]) {
          queued[c] = 1;
          work.push_back(c);
        }
      drop(list[i].cell, list[i].which);
      ++dropped;
    }
  }
  return dropped;
}

std::size_t GridMesh::triangleCount() const {
  std::size_t n = 0;
  for (const auto b : bits_) n += (b & 1) + ((b >> 1) & 1);
  return n;
}

void makeCells(const std::vector<Eigen::Vector3d>& q, const std::vector<char>& on_grid,
               const GridTriangleRule& rule, int row_begin, int row_end, GridMesh& mesh) {
  const int w = mesh.width();
#ifdef _OPENMP
#pragma omp parallel for schedule(static)
#endif
  for (int v = row_begin; v < row_end; ++v)
    for (int u = 0; u + 1 < w; ++u) {
      const int a = v * w + u, b = a + 1, c = a + w, d = c + 1;
      const int cell = mesh.cellAt(u, v);
      const bool ok_a = on_grid[a], ok_b = on_grid[b], ok_c = on_grid[c], ok_d = on_grid[d];
      if (ok_a + ok_b + ok_c + ok_d < 3) continue;
      const auto edge = [&](bool ok_s, int s, bool ok_t, int t) {
        return ok_s && ok_t && rule.edgeAdmitted(q[s], q[t]);
      };
      const bool ab = edge(ok_a, a, ok_b, b), bd = edge(ok_b, b, ok_d, d);
      const bool dc = edge(ok_d, d, ok_c, c), ca = edge(ok_c, c, ok_a, a);
      const bool ad = edge(ok_a, a, ok_d, d), bc = edge(ok_b, b, ok_c, c);
      // The diagonal that keeps more triangles; on a tie the shorter, as a Delaunay flip would.
      const bool ad_shorter = !(ok_a && ok_d && ok_b && ok_c) ||
                              (q[a] - q[d]).squaredNorm() <= (q[b] - q[c]).squaredNorm();
      const bool ad0 = ab && bd && ad && rule.shapeAdmitted(q[a], q[b], q[d]);
      const bool ad1 = ad && dc && ca && rule.shapeAdmitted(q[a], q[d], q[c]);
      const int n_ad = ad0 + ad1;
      bool bc0 = false, bc1 = false;
      if (n_ad < 2 || !ad_shorter) { // else the a-d split wins whatever b-c gives
        bc0 = ab && bc && ca && rule.shapeAdmitted(q[a], q[b], q[c]);
        bc1 = bd && dc && bc && rule.shapeAdmitted(q[b], q[d], q[c]);
      }
      const int n_bc = bc0 + bc1;
      if (n_ad + n_bc == 0) continue;
      const bool split_ad = n_ad != n_bc ? n_ad > n_bc : ad_shorter;
      if (split_ad)
        mesh.setCell(cell, true, ad0, ad1);
      else
        mesh.setCell(cell, false, bc0, bc1);
    }
}

} // namespace detail
} // namespace pcl_ipd
