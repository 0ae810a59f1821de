#pragma once
// Resuming only where the mesh can change (docs/algorithm.md §7): a trusted mesh stays as it is,
// so growth can only happen at its boundary and at the points it does not use. The run is made
// on those and on the mesh around them, with the vertices where that part is cut off from the
// rest finished (EngineInput::mesh_finished), so that its cost follows what is new, not the
// whole cloud.

#include <Eigen/Core>

#include <array>
#include <vector>

namespace pcl_ipd {
namespace detail {

/// Whether each of n points is a vertex of `mesh` that it closes round: its triangles make a
/// closed fan. Exact for an oriented manifold mesh (each triangle (v, a, b) round a closed fan
/// has a neighbour (v, b, c)); a mesh that is not one may be misjudged, which only costs time.
std::vector<char> closedRound(std::size_t n, const std::vector<std::array<int, 3>>& mesh);

struct ResumeCrop {
  std::vector<int> points;    ///< cloud indices in the crop, ascending
  std::vector<int> triangles; ///< ids of the given triangles in it, ascending
  std::vector<int> finished;  ///< crop indices of its vertices with triangles outside it
};

/// The part of the cloud a resumed run can change (`closed` is closedRound() of the mesh), with the
/// given triangles on it: every usable point the mesh does not use and every vertex it does not
/// close round, the points within a few mesh edges of those, and the triangles with a vertex among
/// them. Returns false when that is most of the cloud (cropping would save nothing), fewer than
/// `min_points`, nothing at all, or cuts a component of the mesh in two, and when a mesh vertex is
/// not usable. The mesh must be one the caller trusts: outside the crop it is not checked.
bool cropForResume(const std::vector<Eigen::Vector3d>& points,
                   const std::vector<std::array<int, 3>>& mesh, const std::vector<char>& closed,
                   std::size_t min_points, ResumeCrop& crop);

} // namespace detail
} // namespace pcl_ipd
