// Independent verification of triangle meshes for the pcl_ipd tests.
//
// Nothing here shares code with the library under test: the checker must be able to catch the
// library's mistakes, so it re-derives topology and geometry from the raw index/coordinate arrays.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace pcl_ipd_test {

// Re-declared identically in every support header so that each header can be included alone.
using Points = std::vector<Eigen::Vector3d>;
using Triangles = std::vector<std::array<int, 3>>;

// Vertices are identified by index only: two distinct vertices at the same position are not
// "shared", so triangles meeting there count as touching, i.e. as intersecting.
//
// Topology (edges, fans, components, Euler numbers) is computed on the triangles whose indices are
// in range and pairwise distinct; geometrically degenerate ones still take part in it because they
// are real faces of the mesh. Duplicate triangles take part as well, so a duplicate usually also
// shows up as non-manifold or inconsistent edges.
struct MeshReport {
  std::size_t vertices_used = 0; // distinct vertices of the topologically valid triangles
  std::size_t triangles = 0;     // all input triangles

  std::size_t degenerate_triangles = 0;  // repeated index, or area < 1e-12 * longest_edge^2
  std::size_t duplicate_triangles = 0;   // extra copies of a vertex set seen before (any order)
  std::size_t out_of_range_indices = 0;  // individual indices < 0 or >= points.size()
  std::size_t non_manifold_edges = 0;    // undirected edge used by more than 2 triangles
  std::size_t boundary_edges = 0;        // undirected edge used by exactly 1 triangle
  std::size_t non_manifold_vertices = 0; // incident triangles form more than one edge-connected fan
  std::size_t inconsistent_edges = 0;    // some directed version of the edge occurs twice
  std::size_t self_intersecting_pairs = 0; // 0 when checkMesh() was told to skip the test
  // Informational, not part of isCleanManifold(): consistently oriented interior edges whose two
  // triangles fold back onto each other (normals more than 150 degrees apart). Such folds do not
  // intersect geometrically unless exactly coplanar, but they are a typical reconstruction defect.
  std::size_t folded_edges = 0;

  std::size_t components = 0;     // triangles connected through shared edges
  std::size_t boundary_loops = 0; // sum over components of the boundary graph's cycle rank
  long euler_characteristic = 0;  // V_used - E + F of the whole mesh
  std::vector<long> component_euler;
  std::vector<std::size_t> component_boundary_loops;
  std::vector<int> component_genus; // (2 - chi - b) / 2; meaningful for orientable manifolds only

  double min_angle_deg = 0.0;     // over triangles with in-range indices; 0 for an empty mesh
  double share_below_10deg = 0.0; // fraction of those triangles whose smallest angle is < 10 deg

  bool isCleanManifold() const;
  int genus() const; // handles summed over the components
  std::string summary() const;
};

// check_intersections = false skips the (comparatively expensive) self-intersection search.
MeshReport checkMesh(const Points& pts, const Triangles& tris, bool check_intersections = true);

// Fraction of triangles (with in-range indices) whose right-hand-rule normal of (a, b, c) has a
// positive dot product with outward(centroid). Degenerate triangles count as not outward.
double outwardFraction(const Points& pts, const Triangles& tris,
                       const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& outward);

} // namespace pcl_ipd_test
