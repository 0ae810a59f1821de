#include "engine/mesh_state.h"

#include <cassert>
#include <numeric>
#include <string>

namespace pcl_ipd {
namespace detail {

int labelComponents(const std::vector<Triangle>& tris, int vertex_count, std::vector<int>& label) {
  std::vector<int> parent(vertex_count);
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& t : tris) {
    const int a = findRoot(parent, t[0]);
    for (int s = 1; s < 3; ++s) {
      const int b = findRoot(parent, t[s]);
      if (a != b) parent[b] = a;
    }
  }
  std::vector<int> root_label(vertex_count, -1);
  label.assign(vertex_count, -1);
  int count = 0;
  for (const auto& t : tris) {
    const int root = findRoot(parent, t[0]);
    if (root_label[root] == -1) root_label[root] = count++;
    for (const int v : t) label[v] = root_label[root];
  }
  return count;
}

MeshState::MeshState(int n) : first_edge_(n, -1), out_(2 * n, -1), in_(2 * n, -1) {}

void MeshState::reserve(std::size_t triangles) {
  triangles_.reserve(triangles);
  normals_.reserve(triangles);
  // A closed mesh has 3/2 edges per triangle; open fronts add a few more.
  edges_.reserve(triangles + triangles / 2 + 64);
}

int MeshState::findEdge(int a, int b) const {
  int found = -1;
  for (int e = first_edge_[a]; e != -1 && found == -1;) {
    const Edge& ed = edges_[e];
    const int side = ed.v[0] == a ? 0 : 1;
    if (ed.v[1 - side] == b) found = e;
    e = ed.next[side];
  }
  return found;
}

int MeshState::thirdVertex(int t, int a, int b) const {
  for (int v : triangles_[t])
    if (v != a && v != b) return v;
  return -1;
}

VertexKind MeshState::kind(int v) const {
  if (first_edge_[v] == -1) return VertexKind::Free;
  return out_[2 * v] != -1 ? VertexKind::Front : VertexKind::Fixed;
}

void MeshState::linkAdd(int* slot, int value) {
  // Keep slot[0] filled first so that frontOut()/frontIn() read the single stable entry.
  if (slot[0] == -1)
    slot[0] = value;
  else {
    assert(slot[1] == -1);
    slot[1] = value;
  }
}

void MeshState::linkRemove(int* slot, int value) {
  if (slot[0] == value) {
    slot[0] = slot[1];
    slot[1] = -1;
  } else if (slot[1] == value) {
    slot[1] = -1;
  }
}

int MeshState::createEdge(int a, int b, int t) {
  const int e = static_cast<int>(edges_.size());
  edges_.push_back(Edge{{a, b}, {t, -1}, {first_edge_[a], first_edge_[b]}, EdgeStatus::Active});
  first_edge_[a] = e;
  first_edge_[b] = e;
  return e;
}

void MeshState::unlinkEdge(int e) {
  for (int side = 0; side < 2; ++side) {
    const int v = edges_[e].v[side];
    int* link = &first_edge_[v];
    while (*link != e) {
      Edge& ed = edges_[*link];
      link = &ed.next[ed.v[0] == v ? 0 : 1];
    }
    *link = edges_[e].next[side];
  }
  edges_[e].v[0] = edges_[e].v[1] = -1;
  edges_[e].status = EdgeStatus::Inner; // never again a front edge to retry
}

bool MeshState::removable(int t) const {
  if (t < fixed_ || !alive(t)) return false;
  const Triangle& tri = triangles_[t];
  for (int s = 0; s < 3; ++s) {
    const int v = tri[s], a = tri[(s + 1) % 3], b = tri[(s + 2) % 3];
    const bool inner_a = edges_[findEdge(v, a)].status == EdgeStatus::Inner;
    const bool inner_b = edges_[findEdge(v, b)].status == EdgeStatus::Inner;
    if (inner_a && inner_b && kind(v) == VertexKind::Front) return false;
  }
  return true;
}

void MeshState::removeTriangle(int t, std::vector<std::pair<int, int>>& new_front) {
  new_front.clear();
  const Triangle tri = triangles_[t];
  int edge[3];
  bool inner[3];
  for (int s = 0; s < 3; ++s) {
    edge[s] = findEdge(tri[s], tri[(s + 1) % 3]);
    inner[s] = edges_[edge[s]].status == EdgeStatus::Inner;
  }
  // Front edges go before new ones come: at a vertex already on two front loops, one edge of
  // the triangle leaves its links as another joins them, and the two slots hold only the net.
  for (int s = 0; s < 3; ++s) {
    if (inner[s]) continue;
    const int x = tri[s], y = tri[(s + 1) % 3];
    linkRemove(&out_[2 * y], x);
    linkRemove(&in_[2 * x], y);
    unlinkEdge(edge[s]);
  }
  for (int s = 0; s < 3; ++s) {
    if (!inner[s]) continue;
    Edge& ed = edges_[edge[s]];
    const int x = tri[s], y = tri[(s + 1) % 3];
    // The other triangle traverses y->x; the one now missing traverses x->y.
    ed.tri[0] = ed.tri[0] == t ? ed.tri[1] : ed.tri[0];
    ed.tri[1] = -1;
    ed.status = EdgeStatus::Active;
    linkAdd(&out_[2 * x], y);
    linkAdd(&in_[2 * y], x);
    new_front.emplace_back(x, y);
  }
  triangles_[t] = {-1, -1, -1};
}

bool MeshState::traverses(int t, int a, int b) const {
  const Triangle& tri = triangles_[t];
  for (int s = 0; s < 3; ++s)
    if (tri[s] == a && tri[(s + 1) % 3] == b) return true;
  return false;
}

// Walks round v across inner edges, from its outgoing front edge if it has one, until the fan
// closes or reaches the front again; v is manifold when the walk meets every triangle at v.
bool MeshState::oneFan(int v) const {
  int incident = 0, start = -1;
  forEachEdge(v, [&](int e, int) {
    incident += (edges_[e].tri[0] >= 0) + (edges_[e].tri[1] >= 0);
    if (start < 0) start = e;
  });
  incident /= 2; // each triangle at v has two edges at v
  if (out_[2 * v] != -1) start = findEdge(v, out_[2 * v]);
  const int first = edges_[start].tri[0];
  int e = start, t = first, reached = 0;
  while (reached <= incident) {
    ++reached;
    const int end = edges_[e].v[0] == v ? edges_[e].v[1] : edges_[e].v[0];
    e = findEdge(v, thirdVertex(t, v, end));
    const int next = edges_[e].tri[0] == t ? edges_[e].tri[1] : edges_[e].tri[0];
    if (next < 0 || next == first) break;
    t = next;
  }
  return reached == incident;
}

bool MeshState::adopt(const std::vector<Triangle>& tris,
                      const std::vector<Eigen::Vector3d>& normals, bool fixed, std::string& why) {
  assert(triangles_.empty());
  // Named by triangle, the one index every caller knows (vertices are renumbered on the way).
  const auto at = [](int t) { return "at triangle " + std::to_string(t) + " of the given mesh"; };
  triangles_ = tris;
  normals_ = normals;
  const int count = static_cast<int>(tris.size());
  fixed_ = fixed ? count : 0;
  for (int t = 0; t < count; ++t)
    for (int s = 0; s < 3; ++s) {
      const int x = tris[t][s], y = tris[t][(s + 1) % 3];
      const int e = findEdge(x, y);
      if (e < 0) {
        createEdge(x, y, t);
        continue;
      }
      Edge& ed = edges_[e];
      if (ed.tri[1] >= 0) {
        why = "an edge has more than two triangles, " + at(t);
        return false;
      }
      if (traverses(ed.tri[0], x, y)) {
        why = "two triangles are oriented inconsistently (or repeated), " + at(t);
        return false;
      }
      // A triangle and its reversed copy pass the test above on every edge.
      if (thirdVertex(ed.tri[0], x, y) == tris[t][(s + 2) % 3]) {
        why = "a triangle is repeated the other way round, " + at(t);
        return false;
      }
      ed.tri[1] = t;
      ed.status = EdgeStatus::Inner;
    }
  for (const Edge& ed : edges_) {
    if (ed.tri[1] >= 0) continue;
    // The triangle traverses a -> b, so the one missing must traverse b -> a.
    const bool forward = traverses(ed.tri[0], ed.v[0], ed.v[1]);
    const int a = forward ? ed.v[0] : ed.v[1], b = forward ? ed.v[1] : ed.v[0];
    if (out_[2 * b] != -1 || in_[2 * a] != -1) {
      why = "a vertex lies on two boundary arcs (not vertex-manifold), " + at(ed.tri[0]);
      return false;
    }
    out_[2 * b] = a;
    in_[2 * a] = b;
  }
  for (int v = 0; v < vertexCount(); ++v)
    if (first_edge_[v] != -1 && !oneFan(v)) {
      why =
          "the triangles at a vertex form more than one fan, " + at(edges_[first_edge_[v]].tri[0]);
      return false;
    }
  return true;
}

int MeshState::addTriangle(const Triangle& tri, const Eigen::Vector3d& n,
                           std::vector<std::pair<int, int>>& new_front) {
  const int t = static_cast<int>(triangles_.size());
  triangles_.push_back(tri);
  normals_.push_back(n);
  new_front.clear();

  // Decide every edge before touching the links: an ear both consumes the front edge leaving a
  // vertex and creates a new one there.
  bool glue[3];
  for (int s = 0; s < 3; ++s) glue[s] = isFrontEdge(tri[s], tri[(s + 1) % 3]);

  for (int s = 0; s < 3; ++s) {
    if (!glue[s]) continue;
    const int x = tri[s], y = tri[(s + 1) % 3];
    Edge& ed = edges_[findEdge(x, y)];
    ed.tri[1] = t;
    ed.status = EdgeStatus::Inner;
    linkRemove(&out_[2 * x], y);
    linkRemove(&in_[2 * y], x);
  }
  for (int s = 0; s < 3; ++s) {
    if (glue[s]) continue;
    const int x = tri[s], y = tri[(s + 1) % 3];
    assert(findEdge(x, y) == -1);
    createEdge(x, y, t);
    // The triangle traverses x->y, so the missing one must traverse y->x.
    linkAdd(&out_[2 * y], x);
    linkAdd(&in_[2 * x], y);
    new_front.emplace_back(y, x);
  }
  return t;
}

} // namespace detail
} // namespace pcl_ipd
