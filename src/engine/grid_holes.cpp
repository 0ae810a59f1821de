// Boundary loops of a grid mesh, and the closing of small holes (docs/algorithm.md §10). A hole
// is closed in the chart, the grid as the sensor sees it: the mesh is embedded there, so a loop
// is a simple polygon, and triangles clipped from it inside cover nothing else. They pass the
// same rule as the grid's own, so that no hole is bridged across a depth discontinuity.
#include "engine/grid_holes.h"

#include "engine/energy.h"

#include <algorithm>

namespace pcl_ipd {
namespace detail {
namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

// Relative margin of the chart's orientation tests: rounding must not make a triangle of three
// pixels of one row count as turning either way.
constexpr double kChartMargin = 1e-6;

// Turning counter-clockwise by more than the margin.
bool turnsLeft(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return cross(o, a, b) > kChartMargin * (a - o).norm() * (b - o).norm();
}

// Inside or on triangle abc (counter-clockwise), or within the margin of it.
bool inTriangle(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                const Eigen::Vector2d& c) {
  const auto side = [&](const Eigen::Vector2d& s, const Eigen::Vector2d& t) {
    return cross(s, t, p) >= -kChartMargin * (t - s).norm() * ((p - s).norm() + (t - s).norm());
  };
  return side(a, b) && side(b, c) && side(c, a);
}

// Three pixels that turn counter-clockwise on the pixel lattice itself (exact, in integers): a
// hole's ear must, or it lies in the plane of one row or column of rays.
bool latticeEar(int h, int i, int j, int w) {
  const long long hu = h % w, hv = h / w, iu = i % w, iv = i / w, ju = j % w, jv = j / w;
  return (iu - hu) * (jv - hv) - (iv - hv) * (ju - hu) > 0;
}

bool inPolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& poly) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
        p.x() < poly[j].x() + (poly[i].x() - poly[j].x()) * (p.y() - poly[j].y()) /
                                  (poly[i].y() - poly[j].y()))
      in = !in;
  return in;
}

bool hasEdge(const GridMesh& mesh, int a, int b) {
  std::array<GridMesh::Incident, 8> list;
  const int count = mesh.incident(a, list);
  for (int i = 0; i < count; ++i)
    if (list[i].out == b || list[i].in == b) return true;
  return false;
}

// Whether the loop bounds an empty hole: counter-clockwise in the chart (the outside of a part
// runs clockwise) and with no vertex of the mesh inside.
// Chart coordinates turned as (column, row) order turns.
Eigen::Vector2d flipped(const Eigen::Vector2d& c, int sign) {
  return Eigen::Vector2d(sign * c.x(), c.y());
}

bool emptyHole(const std::vector<int>& loop, const std::vector<Eigen::Vector2d>& xy,
               const GridMesh& mesh, const std::vector<char>& used, const GridChart& chart,
               const std::vector<Eigen::Vector3d>& q, int sign) {
  double area = 0;
  for (std::size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++)
    area += xy[j].x() * xy[i].y() - xy[i].x() * xy[j].y();
  if (!(area > 0)) return false;
  const int w = mesh.width();
  int u0 = w, u1 = -1, v0 = mesh.height(), v1 = -1;
  for (const int p : loop) {
    u0 = std::min(u0, p % w);
    u1 = std::max(u1, p % w);
    v0 = std::min(v0, p / w);
    v1 = std::max(v1, p / w);
  }
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const int p = v * w + u;
      if (!used[p] || std::find(loop.begin(), loop.end(), p) != loop.end()) continue;
      if (inPolygon(flipped(chart.at(q[p], u), sign), xy)) return false;
    }
  return true;
}

// Ear clipping, the best-shaped admitted ear first; false when some step finds none. An ear
// turns left on the lattice and in the chart, and holds none of the loop's vertices, those
// clipped before included.
bool clipEars(std::vector<int> poly, std::vector<Eigen::Vector2d> xy,
              const std::vector<Eigen::Vector3d>& q, const GridTriangleRule& rule,
              const GridMesh& mesh, std::vector<std::array<int, 3>>& out) {
  const std::vector<int> all = poly;
  const std::vector<Eigen::Vector2d> all_xy = xy;
  const int w = mesh.width();
  const auto earAt = [&](std::size_t h, std::size_t i, std::size_t j) {
    if (!latticeEar(poly[h], poly[i], poly[j], w) || !turnsLeft(xy[h], xy[i], xy[j])) return false;
    for (std::size_t k = 0; k < all.size(); ++k)
      if (all[k] != poly[h] && all[k] != poly[i] && all[k] != poly[j] &&
          inTriangle(all_xy[k], xy[h], xy[i], xy[j]))
        return false;
    return rule.admits(q[poly[h]], q[poly[i]], q[poly[j]]);
  };
  while (poly.size() > 3) {
    const std::size_t m = poly.size();
    std::size_t best = m;
    double best_shape = -1;
    for (std::size_t i = 0; i < m; ++i) {
      const std::size_t h = (i + m - 1) % m, j = (i + 1) % m;
      if (hasEdge(mesh, poly[h], poly[j]) || !earAt(h, i, j)) continue;
      const double shape = sinMinAngle(q[poly[h]], q[poly[i]], q[poly[j]]);
      if (shape > best_shape) {
        best_shape = shape;
        best = i;
      }
    }
    if (best == m) return false;
    const std::size_t h = (best + m - 1) % m, j = (best + 1) % m;
    out.push_back({poly[h], poly[best], poly[j]});
    poly.erase(poly.begin() + static_cast<std::ptrdiff_t>(best));
    xy.erase(xy.begin() + static_cast<std::ptrdiff_t>(best));
  }
  if (!earAt(0, 1, 2)) return false;
  out.push_back({poly[0], poly[1], poly[2]});
  return true;
}

} // namespace

std::vector<std::vector<int>> gridLoops(const GridMesh& mesh, std::vector<char>& used) {
  const int n = mesh.width() * mesh.height();
  std::vector<int> next(n, -1);
  used.assign(n, 1);
  std::array<GridMesh::Incident, 8> list;
  const int w = mesh.width();
#ifdef _OPENMP
#pragma omp parallel for schedule(static) private(list)
#endif
  for (int p = 0; p < n; ++p) {
    if (mesh.inside(p % w, p / w)) continue;
    const int count = mesh.incident(p, list);
    used[p] = count > 0;
    for (int i = 0; i < count; ++i) {
      bool glued = false;
      for (int j = 0; j < count && !glued; ++j) glued = list[j].out == list[i].in;
      // The edge in -> p has no triangle on its other side: the front runs p -> in.
      if (!glued) next[p] = list[i].in;
    }
  }
  std::vector<std::vector<int>> loops;
  std::vector<char> seen(n, 0);
  for (int p = 0; p < n; ++p) {
    if (next[p] < 0 || seen[p]) continue;
    std::vector<int> loop;
    for (int x = p; x >= 0 && !seen[x]; x = next[x]) {
      seen[x] = 1;
      loop.push_back(x);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

std::vector<std::array<int, 3>> closeGridHoles(const std::vector<Eigen::Vector3d>& q,
                                               const GridChart& chart, const GridTriangleRule& rule,
                                               const GridMesh& mesh, const std::vector<char>& used,
                                               int max_edges,
                                               std::vector<std::vector<int>>& loops) {
  const int sign = chart.chart_sign; // (sign x, y) turns as (column, row) does
  const int count = static_cast<int>(loops.size());
  // Holes are apart from each other, so each is closed on its own; the results are taken in
  // loop order, whatever the threads.
  std::vector<std::vector<std::array<int, 3>>> ears(count);
  std::vector<char> closed(count, 0);
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 64)
#endif
  for (int l = 0; l < count; ++l) {
    const std::vector<int>& loop = loops[l];
    if (static_cast<int>(loop.size()) > max_edges || loop.size() < 3) continue;
    std::vector<Eigen::Vector2d> xy(loop.size());
    for (std::size_t i = 0; i < loop.size(); ++i)
      xy[i] = flipped(chart.at(q[loop[i]], loop[i] % mesh.width()), sign);
    closed[l] = emptyHole(loop, xy, mesh, used, chart, q, sign) &&
                clipEars(loop, xy, q, rule, mesh, ears[l]);
  }
  std::vector<std::array<int, 3>> made;
  std::vector<std::vector<int>> open;
  for (int l = 0; l < count; ++l) {
    if (closed[l])
      made.insert(made.end(), ears[l].begin(), ears[l].end());
    else
      open.push_back(std::move(loops[l]));
  }
  loops = std::move(open);
  return made;
}

} // namespace detail
} // namespace pcl_ipd
