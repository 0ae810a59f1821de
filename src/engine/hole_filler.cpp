#include "engine/hole_filler.h"

#include "engine/energy.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>

namespace pcl_ipd {
namespace detail {

std::vector<std::vector<int>> frontLoops(const MeshState& mesh) {
  std::vector<std::vector<int>> loops;
  const int n = mesh.vertexCount();
  std::vector<char> seen(n, 0);
  for (int v = 0; v < n; ++v) {
    if (seen[v] || mesh.kind(v) != VertexKind::Front) continue;
    std::vector<int> loop;
    // Bounded by n so that a broken invariant can never hang the caller.
    for (int x = v; x != -1 && !seen[x] && static_cast<int>(loop.size()) < n;
         x = mesh.frontOut(x)) {
      seen[x] = 1;
      loop.push_back(x);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

namespace {

constexpr int kRetractRounds = 2;
// A free point is put into a triangle it lies over when it is no farther off its plane than
// this share of the triangle's longest edge: the three triangles then stay along the surface,
// and a point farther off is an outlier or another layer.
constexpr double kInsertDepth = 0.25;
// ... and through the nearest edge when the corner opposite it weighs less than this.
constexpr double kEdgeWeight = 0.2;
// A loop whose component has fewer triangles than this is the outline of a small patch, not a
// hole in a surface: retracting it would only delete the patch.
constexpr std::size_t kMinHostTriangles = 64;

bool hostIsLarge(const MeshState& mesh, const std::vector<int>& loop) {
  std::vector<int> seen, todo;
  const auto visit = [&](int t) {
    if (t >= 0 && std::find(seen.begin(), seen.end(), t) == seen.end()) {
      seen.push_back(t);
      todo.push_back(t);
    }
  };
  mesh.forEachEdge(loop.front(), [&](int e, int) { visit(mesh.edgeTriangle(e, 0)); });
  while (!todo.empty() && seen.size() < kMinHostTriangles) {
    const Triangle t = mesh.triangles()[todo.back()];
    todo.pop_back();
    for (int s = 0; s < 3; ++s) {
      const int e = mesh.findEdge(t[s], t[(s + 1) % 3]);
      visit(mesh.edgeTriangle(e, 0));
      visit(mesh.edgeTriangle(e, 1));
    }
  }
  return seen.size() >= kMinHostTriangles;
}

// Closes a loop by the triangulation of its polygon whose worst triangle is best (largest
// smallest angle), among those whose every triangle passes the rule all triangles obey. Ear
// clipping alone fails where a loop vertex lies almost on the line of its two neighbours: that
// ear is a sliver, and only a triangle reaching across the loop can take the vertex.
bool closeLoop(Grower& g, const std::vector<Eigen::Vector3d>& pos, const std::vector<int>& loop) {
  const int m = static_cast<int>(loop.size());
  if (m < 3) return false;
  // quality[i][j]: best worst-sine over triangulations of the sub-polygon loop[i..j] closed by
  // the chord j->i; apex[i][j]: the apex k of its triangle (loop[i], loop[k], loop[j]).
  std::vector<std::vector<double>> quality(m, std::vector<double>(m, -1.0));
  std::vector<std::vector<int>> apex(m, std::vector<int>(m, -1));
  for (int i = 0; i + 1 < m; ++i) quality[i][i + 1] = 2.0; // an edge of the loop: nothing to do
  for (int span = 2; span < m; ++span)
    for (int i = 0; i + span < m; ++i) {
      const int j = i + span;
      for (int k = i + 1; k < j; ++k) {
        const double inner = std::min(quality[i][k], quality[k][j]);
        if (inner <= quality[i][j]) continue;
        const double q = sinMinAngle(pos[loop[i]], pos[loop[k]], pos[loop[j]]);
        if (std::min(q, inner) <= quality[i][j] || !g.admissible(loop[i], loop[k], loop[j]))
          continue;
        quality[i][j] = std::min(q, inner);
        apex[i][j] = k;
      }
    }
  if (apex[0][m - 1] < 0) return false;
  std::vector<Triangle> chosen;
  std::vector<std::pair<int, int>> todo = {{0, m - 1}};
  while (!todo.empty()) {
    const auto [i, j] = todo.back();
    todo.pop_back();
    if (j - i < 2) continue;
    const int k = apex[i][j];
    chosen.push_back({loop[i], loop[k], loop[j]});
    todo.push_back({i, k});
    todo.push_back({k, j});
  }
  // Added ear by ear, so that the front stays one loop through every vertex: a triangle is
  // added once two of its edges are on the front. Each is checked again against the mesh as it
  // now is; a refusal leaves a smaller loop, still a valid mesh.
  std::vector<int> polygon = loop;
  while (!chosen.empty()) {
    bool added = false;
    for (std::size_t c = 0; c < chosen.size() && !added; ++c) {
      const std::size_t n = polygon.size();
      for (std::size_t b = 0; b < n && !added; ++b) {
        const int pa = polygon[(b + n - 1) % n], pb = polygon[b], pc = polygon[(b + 1) % n];
        const Triangle& t = chosen[c];
        bool match = false;
        for (int r = 0; r < 3; ++r)
          match = match || (t[r] == pa && t[(r + 1) % 3] == pb && t[(r + 2) % 3] == pc);
        if (!match) continue;
        if (!g.admissible(pa, pb, pc)) return false;
        g.commit({pa, pb, pc}, pa, pb);
        polygon.erase(polygon.begin() + static_cast<std::ptrdiff_t>(b));
        chosen.erase(chosen.begin() + static_cast<std::ptrdiff_t>(c));
        added = true;
      }
    }
    if (!added) return false;
  }
  return true;
}

// A loop that no triangulation closes is usually a crack: a vertex almost on the line of its
// neighbours, where any triangle would be a sliver. Taking out the triangle beyond one loop edge
// opens the crack into a wider loop, which often closes well (an edge flip, in effect). The
// triangle is put back when that fails.
bool closeByPeeling(Grower& g, const std::vector<Eigen::Vector3d>& pos,
                    const std::vector<int>& loop) {
  MeshState& mesh = g.mesh();
  const std::size_t m = loop.size();
  // Longest edge first: a crack's long side is the one whose far triangle opens it.
  std::vector<std::size_t> order(m);
  for (std::size_t b = 0; b < m; ++b) order[b] = b;
  const auto length = [&](std::size_t b) { return (pos[loop[(b + 1) % m]] - pos[loop[b]]).norm(); };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t x, std::size_t y) { return length(x) > length(y); });
  for (const std::size_t b : order) {
    const int u = loop[b], v = loop[(b + 1) % m];
    const int e = mesh.findEdge(u, v);
    if (e < 0 || !mesh.isFrontEdge(u, v)) continue;
    const int t = mesh.frontTriangle(e);
    const int x = mesh.thirdVertex(t, u, v);
    if (std::find(loop.begin(), loop.end(), x) != loop.end() || !mesh.removable(t)) continue;
    const Triangle tri = mesh.triangles()[t];
    g.remove(t);
    std::vector<int> wider = loop;
    wider.insert(wider.begin() + static_cast<std::ptrdiff_t>(b + 1), x);
    if (closeLoop(g, pos, wider)) return true;
    // closeLoop gives up before adding anything unless its plan holds; if part went in, the
    // rest of the loop stays open, a valid mesh either way.
    if (!(mesh.isFrontEdge(u, x) && mesh.isFrontEdge(x, v))) return false;
    g.commit(tri, -1, -1);
  }
  return false;
}

// Replaces the triangles `old` by `parts`, if every part passes the rule every triangle obeys;
// the mesh is left as it was otherwise.
bool replaceTriangles(Grower& g, const std::vector<int>& old, const std::vector<Triangle>& parts) {
  MeshState& mesh = g.mesh();
  for (const int t : old)
    if (!mesh.alive(t) || !mesh.removable(t)) return false;
  std::vector<Triangle> taken;
  for (const int t : old) {
    taken.push_back(mesh.triangles()[t]);
    g.remove(t);
  }
  std::size_t added = 0;
  while (added < parts.size() && g.admissible(parts[added][0], parts[added][1], parts[added][2]))
    g.commit(parts[added++], -1, -1);
  if (added == parts.size()) return true;
  // Undone newest first, which always succeeds: each step reverses one that was just made.
  for (std::size_t k = added; k > 0; --k) g.remove(static_cast<int>(mesh.triangles().size() - k));
  for (auto t = taken.rbegin(); t != taken.rend(); ++t) g.commit(*t, -1, -1);
  return false;
}

// Puts the free point p back into the mesh by splitting triangle t into three around it.
bool splitAt(Grower& g, int t, int p) {
  const Triangle tri = g.mesh().triangles()[t];
  return replaceTriangles(g, {t}, {{tri[0], tri[1], p}, {tri[1], tri[2], p}, {tri[2], tri[0], p}});
}

// Puts the free point p, which lies near edge s of triangle t, back into the mesh by splitting
// that edge and both its triangles: splitting t alone would leave a sliver standing on it.
bool splitEdgeAt(Grower& g, int t, int s, int p) {
  const MeshState& mesh = g.mesh();
  const Triangle tri = mesh.triangles()[t];
  const int a = tri[s], b = tri[(s + 1) % 3], c = tri[(s + 2) % 3];
  const int e = mesh.findEdge(a, b);
  int u = -1;
  for (int side = 0; side < 2; ++side)
    if (mesh.edgeTriangle(e, side) >= 0 && mesh.edgeTriangle(e, side) != t)
      u = mesh.edgeTriangle(e, side);
  if (u < 0) return false;
  const int d = mesh.thirdVertex(u, a, b);
  return replaceTriangles(g, {t, u}, {{a, p, c}, {p, b, c}, {b, p, d}, {p, a, d}});
}

// Of the triangles `candidates`, the one the free point p lies over (seen along its normal),
// nearest to p along that normal and no farther off its plane than `depth_share` of its longest
// edge; -1 if none.
int triangleUnder(const MeshState& mesh, const std::vector<Eigen::Vector3d>& pos, int p,
                  const std::vector<int>& candidates, double depth_share) {
  int best = -1;
  double best_d = 0;
  for (const int t : candidates) {
    if (!mesh.alive(t)) continue;
    const Triangle& tri = mesh.triangles()[t];
    double size = 0;
    for (int s = 0; s < 3; ++s) size = std::max(size, (pos[tri[(s + 1) % 3]] - pos[tri[s]]).norm());
    const double d = depthOver(pos[p], pos[tri[0]], pos[tri[1]], pos[tri[2]], mesh.normal(t), 0.0);
    if (d <= depth_share * size && (best < 0 || d < best_d)) {
      best = t;
      best_d = d;
    }
  }
  return best;
}

// The live triangle with the vertices of `tri`, in its winding; -1 if there is none.
int liveTriangle(const MeshState& mesh, const Triangle& tri) {
  const int e = mesh.findEdge(tri[0], tri[1]);
  for (int side = 0; e >= 0 && side < 2; ++side) {
    const int t = mesh.edgeTriangle(e, side);
    if (t >= 0 && mesh.alive(t) && mesh.triangles()[t] == tri) return t;
  }
  return -1;
}

// Puts the free point p into triangle t, which it lies over: through the nearest edge when p is
// near one (splitting t alone would leave a sliver standing on that edge), else into t alone.
bool putInto(Grower& g, int t, int p) {
  const MeshState& mesh = g.mesh();
  const auto& pos = g.positions();
  const Triangle tri = mesh.triangles()[t];
  Eigen::Vector3d weights;
  int edge = -1;
  if (edgeWeights(pos[p], pos[tri[0]], pos[tri[1]], pos[tri[2]], mesh.normal(t), weights) &&
      weights.minCoeff(&edge) >= kEdgeWeight)
    edge = -1;
  if (edge >= 0 && splitEdgeAt(g, t, edge, p)) return true;
  // A refused edge split puts t back under a new id.
  const int again = liveTriangle(mesh, tri);
  return again >= 0 && splitAt(g, again, p);
}

// A point left out when a pleat was remeshed goes back into the new triangle (id >= first) it
// lies over, where it can.
void reinsert(Grower& g, int p, std::size_t first) {
  const MeshState& mesh = g.mesh();
  std::vector<int> fresh;
  for (std::size_t t = first; t < mesh.triangles().size(); ++t)
    fresh.push_back(static_cast<int>(t));
  const int t =
      triangleUnder(mesh, g.positions(), p, fresh, std::numeric_limits<double>::infinity());
  if (t >= 0) putInto(g, t, p);
}

// A small loop whose own triangle would stand across the surface sits in a pleat of the mesh
// (noisy or doubly scanned patches). The triangles at its vertices are taken out, and the
// wider loop around them is closed afresh, and the points left inside it are put back where
// they can be. The triangles go back when the wider loop cannot be closed.
bool closeByReplacingRing(Grower& g, const std::vector<Eigen::Vector3d>& pos,
                          const std::vector<int>& loop, int max_edges) {
  MeshState& mesh = g.mesh();
  const std::vector<Triangle> removed = g.peelAround(loop);
  std::vector<int> wider;
  for (const Triangle& t : removed)
    for (int v : t)
      if (wider.empty() && mesh.kind(v) == VertexKind::Front)
        for (int x = v; static_cast<int>(wider.size()) <= 3 * max_edges;) {
          wider.push_back(x);
          x = mesh.frontOut(x);
          if (x == v || x < 0) break;
        }
  const std::size_t before = mesh.triangles().size();
  if (!wider.empty() && static_cast<int>(wider.size()) <= 3 * max_edges &&
      closeLoop(g, pos, wider)) {
    for (const Triangle& t : removed)
      for (int v : t)
        if (mesh.kind(v) == VertexKind::Free) reinsert(g, v, before);
    return true;
  }
  if (mesh.triangles().size() != before) return false; // part of it went in: a valid mesh
  for (auto t = removed.rbegin(); t != removed.rend(); ++t) g.commit(*t, -1, -1);
  return false;
}

} // namespace

namespace {

// The triangles at the meshed points of p's list, each once.
void trianglesNear(const MeshState& mesh, const PreparedCloud& cloud, int p,
                   std::vector<int>& near) {
  near.clear();
  const int* nb = cloud.neighbours(p);
  for (int e = 0; e < cloud.neighbourCount(p); ++e)
    mesh.forEachEdge(nb[e], [&](int edge, int) {
      for (int side = 0; side < 2; ++side) {
        const int t = mesh.edgeTriangle(edge, side);
        if (t >= 0 && std::find(near.begin(), near.end(), t) == near.end()) near.push_back(t);
      }
    });
}

} // namespace

std::vector<int> pointsOnFixedMesh(const Grower& grower) {
  const MeshState& mesh = grower.mesh();
  const PreparedCloud& cloud = grower.cloud();
  std::vector<int> covered, near;
  for (int p = 0; p < static_cast<int>(cloud.pos.size()); ++p) {
    if (!cloud.usable[p] || mesh.kind(p) != VertexKind::Free) continue;
    trianglesNear(mesh, cloud, p, near);
    near.erase(
        std::remove_if(near.begin(), near.end(), [&](int t) { return t >= mesh.fixedTriangles(); }),
        near.end());
    if (triangleUnder(mesh, grower.positions(), p, near, kInsertDepth) >= 0) covered.push_back(p);
  }
  return covered;
}

std::size_t insertFreePoints(Grower& grower) {
  MeshState& mesh = grower.mesh();
  const PreparedCloud& cloud = grower.cloud();
  const auto& pos = grower.positions();
  std::size_t inserted = 0;
  std::vector<int> near;
  for (int p = 0; p < static_cast<int>(pos.size()); ++p) {
    if (!cloud.usable[p] || mesh.kind(p) != VertexKind::Free) continue;
    if (grower.cancelled()) break;
    trianglesNear(mesh, cloud, p, near);
    const int t = triangleUnder(mesh, pos, p, near, kInsertDepth);
    if (t >= 0 && putInto(grower, t, p)) ++inserted;
  }
  return inserted;
}

std::size_t fillSmallHoles(Grower& grower, int max_edges) {
  if (max_edges < 3) return 0;
  std::size_t closed = 0;
  const auto small = [&](const std::vector<int>& loop) {
    return static_cast<int>(loop.size()) <= max_edges;
  };
  for (const auto& loop : frontLoops(grower.mesh()))
    if (small(loop) && (closeLoop(grower, grower.positions(), loop) ||
                        closeByPeeling(grower, grower.positions(), loop) ||
                        closeByReplacingRing(grower, grower.positions(), loop, max_edges)))
      ++closed;
  // A small loop that ear clipping cannot close usually sits in a fold the growth made (a
  // doubly scanned patch, a sparse crease): peel the triangles around it and grow it again.
  for (int round = 0; round < kRetractRounds; ++round) {
    std::vector<std::vector<int>> stuck;
    for (auto& loop : frontLoops(grower.mesh()))
      if (small(loop) && hostIsLarge(grower.mesh(), loop)) stuck.push_back(std::move(loop));
    if (stuck.empty()) break;
    for (const auto& loop : stuck) grower.retractAndRegrow(loop);
    for (const auto& loop : frontLoops(grower.mesh()))
      if (small(loop) && closeLoop(grower, grower.positions(), loop)) ++closed;
  }
  return closed;
}

} // namespace detail
} // namespace pcl_ipd
