#pragma once
// Front and mesh topology: triangles, edges with their faces, and the directed front.
//
// A front edge s->t is an edge with one triangle, and that triangle traverses t->s: the triangle
// still missing on it must traverse s->t. Between operations every vertex has at most one
// outgoing and one incoming front edge (paper defs. 1-6 made precise in docs/algorithm.md §3);
// while a front merge (case E) is being applied a vertex may briefly hold two of each.

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace pcl_ipd {
namespace detail {

enum class EdgeStatus : std::uint8_t { Active, Boundary, Inner };

enum class VertexKind : std::uint8_t { Free, Front, Fixed };

using Triangle = std::array<int, 3>;

/// The root of v in a union-find forest over vertices (path halving).
inline int findRoot(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

/// The connected component of every vertex of `tris` (-1 for the others, of `vertex_count`),
/// numbered in the order of each component's first triangle, so that they are deterministic;
/// returns how many there are.
int labelComponents(const std::vector<Triangle>& tris, int vertex_count, std::vector<int>& label);

class MeshState {
public:
  explicit MeshState(int vertex_count);
  /// Room for this many triangles, so that a large mesh never pays for re-allocations.
  void reserve(std::size_t triangles);

  int vertexCount() const { return static_cast<int>(first_edge_.size()); }
  const std::vector<Triangle>& triangles() const { return triangles_; }
  const Eigen::Vector3d& normal(int t) const { return normals_[t]; }

  /// Edge id of {a,b}, or -1.
  int findEdge(int a, int b) const;
  EdgeStatus status(int e) const { return edges_[e].status; }
  void setStatus(int e, EdgeStatus s) { edges_[e].status = s; }
  /// The one triangle of a front edge.
  int frontTriangle(int e) const { return edges_[e].tri[0]; }
  /// Triangle `side` (0 or 1) of edge e; -1 for side 1 of a front edge.
  int edgeTriangle(int e, int side) const { return edges_[e].tri[side]; }
  /// Vertex of triangle t that is neither a nor b.
  int thirdVertex(int t, int a, int b) const;

  VertexKind kind(int v) const;
  /// The front successor / predecessor of v (-1 when v is not on the front).
  int frontOut(int v) const { return out_[2 * v]; }
  int frontIn(int v) const { return in_[2 * v]; }
  bool isFrontEdge(int s, int t) const { return out_[2 * s] == t || out_[2 * s + 1] == t; }

  /// Adds (a,b,c), counter-clockwise about its outward normal `n`. Each directed edge that is a
  /// front edge is glued (becomes inner); each other edge must be new and becomes a front edge,
  /// reported through `new_front` as (s,t).
  int addTriangle(const Triangle& tri, const Eigen::Vector3d& n,
                  std::vector<std::pair<int, int>>& new_front);

  /// Loads a whole mesh into an empty state: `tris` (counter-clockwise about the normals
  /// `normals`) become triangles 0..n-1, their edges with one triangle the front. They are fixed:
  /// removable() is false for them, so that they stay as they are. Returns false, with the
  /// reason in `why` and the state unusable, unless the mesh is edge- and vertex-manifold and
  /// consistently oriented, with no triangle repeated. Unless `fixed`, they can be removed as
  /// any other.
  bool adopt(const std::vector<Triangle>& tris, const std::vector<Eigen::Vector3d>& normals,
             bool fixed, std::string& why);
  /// Triangles below this id were adopted and stay as they are.
  int fixedTriangles() const { return fixed_; }

  /// Whether removing triangle t keeps every vertex on at most one front loop: a vertex whose
  /// two edges in t are both inner must not already be on the front. Adopted triangles are
  /// never removable.
  bool removable(int t) const;
  /// Removes triangle t (it stays as a tombstone, see alive()). Its inner edges become front
  /// edges, reported through `new_front`; its front edges disappear.
  void removeTriangle(int t, std::vector<std::pair<int, int>>& new_front);
  bool alive(int t) const { return triangles_[t][0] >= 0; }

  /// Calls f(edge id, other endpoint) for every edge at v.
  template <class F> void forEachEdge(int v, F&& f) const {
    for (int e = first_edge_[v]; e != -1;) {
      const Edge& ed = edges_[e];
      const int side = ed.v[0] == v ? 0 : 1;
      f(e, ed.v[1 - side]);
      e = ed.next[side];
    }
  }

  int edgeVertex(int e, int side) const { return edges_[e].v[side]; }

private:
  struct Edge {
    int v[2];
    int tri[2];
    int next[2]; // next edge in the incidence list of v[0] / v[1]
    EdgeStatus status;
  };

  int createEdge(int a, int b, int t);
  /// Whether triangle t traverses a -> b.
  bool traverses(int t, int a, int b) const;
  /// The triangles at v form one fan (adopt()).
  bool oneFan(int v) const;
  void unlinkEdge(int e);
  static void linkAdd(int* slot, int value);
  static void linkRemove(int* slot, int value);

  std::vector<Edge> edges_;
  std::vector<int> first_edge_;
  std::vector<int> out_, in_; // two slots per vertex
  std::vector<Triangle> triangles_;
  std::vector<Eigen::Vector3d> normals_;
  int fixed_ = 0;
};

} // namespace detail
} // namespace pcl_ipd
