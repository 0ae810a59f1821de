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
  for (const auto& loop : frontLoops(grower.mesh())) {
    if (static_cast<int>(loop.size()) > max_edges) continue;
    if (closeLoop(grower, grower.positions(), loop)) ++closed;
  }
  return closed;
}

} // namespace detail
} // namespace pcl_ipd
