#include "engine/hole_filler.h"

#include "engine/energy.h"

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

// One ear (a, b, c) of the loop, b being removed; its cost is the length of the new edge.
bool earCost(Grower& g, const std::vector<Eigen::Vector3d>& pos, int a, int b, int c, bool last,
             double& cost) {
  const MeshState& mesh = g.mesh();
  const Eigen::Vector3d &pa = pos[a], &pb = pos[b], &pc = pos[c];
  if (sinMinAngle(pa, pb, pc) <= 0) return false;
  if (!last && (mesh.findEdge(c, a) != -1 || !g.cloud().local(c, a))) return false;
  if (!g.foldFree(a, b, c) || !g.foldFree(b, c, a) || (last && !g.foldFree(c, a, b))) return false;
  if (!g.fansStayFlat(a, b, c) || !g.integrity().fits(a, b, c)) return false;
  cost = last ? 0.0 : (pc - pa).norm();
  return true;
}

bool closeLoop(Grower& g, const std::vector<Eigen::Vector3d>& pos, std::vector<int> loop) {
  while (loop.size() >= 3) {
    const std::size_t m = loop.size();
    double best = std::numeric_limits<double>::max();
    std::size_t best_b = m;
    for (std::size_t b = 0; b < m; ++b) {
      double cost;
      if (earCost(g, pos, loop[(b + m - 1) % m], loop[b], loop[(b + 1) % m], m == 3, cost) &&
          cost < best) {
        best = cost;
        best_b = b;
      }
    }
    if (best_b == m) return false;
    const int a = loop[(best_b + m - 1) % m], b = loop[best_b], c = loop[(best_b + 1) % m];
    g.commit({a, b, c}, a, b);
    loop.erase(loop.begin() + static_cast<std::ptrdiff_t>(best_b));
    if (m == 3) return true;
  }
  return false;
}

} // namespace

std::size_t fillSmallHoles(Grower& grower, int max_edges) {
  if (max_edges < 3) return 0;
  std::size_t closed = 0;
  const auto small = [&](const std::vector<int>& loop) {
    return static_cast<int>(loop.size()) <= max_edges;
  };
  for (const auto& loop : frontLoops(grower.mesh()))
    if (small(loop) && closeLoop(grower, grower.positions(), loop)) ++closed;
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
