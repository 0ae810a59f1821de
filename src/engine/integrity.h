#pragma once
// Geometric integrity (paper §III.A/§III.D): a new triangle may meet the existing mesh only in
// the vertices and edges it shares with it.

#include "engine/mesh_state.h"
#include "engine/triangle_grid.h"

#include <Eigen/Core>

#include <vector>

namespace pcl_ipd {
namespace detail {

/// A triangle with the identities of its vertices, so that shared vertices are recognised by
/// index rather than by a fragile coordinate comparison.
struct IndexedTriangle {
  int id[3];
  Eigen::Vector3d p[3];
};

/// True when T and U have a common point that is not one of their shared vertices or (for a
/// shared edge) a point of that edge. Touching within a tolerance relative to the triangles'
/// size counts as meeting, so the answer errs on the safe side.
bool trianglesConflict(const IndexedTriangle& t, const IndexedTriangle& u);

/// The fold test of edge s->t whose existing triangle has unit normal `n`: the new triangle
/// (s, t, x) must turn away from it by less than the angle whose cosine is `cos_max`. With
/// cos_max = 0 this is the paper's F1 (x strictly in front of the edge).
bool foldAllowed(const Eigen::Vector3d& s, const Eigen::Vector3d& t, const Eigen::Vector3d& n,
                 const Eigen::Vector3d& x, double cos_max);

/// Barycentric weights of q seen along n (the unit normal of triangle (a, b, c)): weights[s] is
/// that of the corner opposite edge s -> s+1. False for a degenerate triangle.
bool edgeWeights(const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 const Eigen::Vector3d& c, const Eigen::Vector3d& n, Eigen::Vector3d& weights);

/// How far q lies off the plane of triangle (a, b, c), whose unit normal is n, when q seen
/// along n lies inside the triangle with each barycentric weight above `margin`; infinity
/// otherwise (and for a degenerate triangle).
double depthOver(const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 const Eigen::Vector3d& c, const Eigen::Vector3d& n, double margin);

/// Tests planned triangles against the mesh through the triangle grid.
class IntegrityChecker {
public:
  IntegrityChecker(const std::vector<Eigen::Vector3d>& pos, const MeshState& mesh,
                   TriangleGrid& grid)
      : pos_(pos), mesh_(mesh), grid_(grid) {}

  /// (a,b,c) with its positions, for trianglesConflict().
  IndexedTriangle make(int a, int b, int c) const;
  /// No existing triangle (but `skip`, if given) conflicts with (a,b,c).
  bool fits(int a, int b, int c, int skip = -1);
  /// fits(), and (a,b,c) would not lie over mesh that already exists: no nearby triangle,
  /// within half the new triangle's size of its plane, overlaps it when both are seen along
  /// its normal. `extra`, when given, is a triangle not yet in the mesh that (a,b,c) must not
  /// conflict with either. Within `sheet_depth` of its plane (the gap to a second sheet of the
  /// surface near its vertices, 0 where there is none), no nearby triangle facing the same way
  /// may overlap it either. One grid query serves all three tests.
  bool clear(int a, int b, int c, const IndexedTriangle* extra = nullptr, double sheet_depth = 0);

private:
  const std::vector<Eigen::Vector3d>& pos_;
  const MeshState& mesh_;
  TriangleGrid& grid_;
  std::vector<int> ids_;
};

} // namespace detail
} // namespace pcl_ipd
