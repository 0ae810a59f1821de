// Growth resumed from triangles that exist (docs/algorithm.md §7-8): a caller's mesh, or the
// meshes of blocks grown on their own.
#include "engine/grower.h"

#include <string>

namespace pcl_ipd {
namespace detail {

bool Grower::adopt(const std::vector<Triangle>& given, const Adoption& how, std::string& why) {
  const int n = mesh_.vertexCount();
  std::vector<Eigen::Vector3d> normals;
  normals.reserve(given.size());
  for (std::size_t t = 0; t < given.size(); ++t) {
    const Triangle& tri = given[t];
    const auto which = [t] { return "triangle " + std::to_string(t) + " of the given mesh"; };
    for (const int v : tri)
      if (v < 0 || v >= n || !cloud_.usable[v]) {
        why = which() + " uses a point that is out of range, not finite, or a copy of another";
        return false;
      }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0] ||
        !wellShaped(tri[0], tri[1], tri[2])) {
      why = which() + " is degenerate (an angle below the minimum triangle angle)";
      return false;
    }
    normals.push_back(triangleNormal(tri[0], tri[1], tri[2]));
  }
  if (!mesh_.adopt(given, normals, how.fixed, why)) {
    why = "the given mesh is not an oriented manifold: " + why;
    return false;
  }
  if (how.finished && !how.finished->empty()) {
    finished_.assign(n, 0);
    for (std::size_t i = 0; i < how.finished->size(); ++i) {
      const int v = (*how.finished)[i];
      if (v < 0 || v >= n || mesh_.kind(v) == VertexKind::Free) {
        why = "finished point " + std::to_string(i) +
              " of the list is not a vertex of the given mesh";
        return false;
      }
      finished_[v] = 1;
    }
  }
  bool clear = true;
  const auto conflict = [&](std::size_t t) {
    if (clear) why = "triangle " + std::to_string(t) + " of the given mesh intersects another";
    clear = false;
    if (how.conflicts) how.conflicts->push_back(static_cast<int>(t));
    return !how.conflicts; // stop at the first unless all are wanted
  };
  for (std::size_t t = 0; t < given.size(); ++t) {
    const Triangle& tri = given[t];
    if (!how.tested && !integrity_.fits(tri[0], tri[1], tri[2])) {
      if (conflict(t)) return false;
      continue;
    }
    grid_.insert(static_cast<int>(t), pos_[tri[0]], pos_[tri[1]], pos_[tri[2]]);
    joinParts(tri);
    if (how.announce && callbacks_.observer) callbacks_.observer->triangle(tri, -1, -1);
  }
  for (std::size_t t = 0; how.tested && t < given.size(); ++t) {
    const Triangle& tri = given[t];
    const int id = static_cast<int>(t);
    if (how.tested(id) && !integrity_.fits(tri[0], tri[1], tri[2], id) && conflict(t)) return false;
  }
  if (!clear) return false;
  for (int v = 0; v < n; ++v)
    if (mesh_.kind(v) != VertexKind::Free) ++used_;
  for (int r = 0; r < static_cast<int>(parent_.size()); ++r) components_ += parent_[r] == r;
  // The given front in vertex order, so that the resumed growth is deterministic.
  for (int v = 0; v < n; ++v)
    if (mesh_.frontOut(v) >= 0) queue_.emplace_back(v, mesh_.frontOut(v));
  return true;
}

} // namespace detail
} // namespace pcl_ipd
