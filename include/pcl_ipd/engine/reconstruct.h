#pragma once
/// \file reconstruct.h
/// \brief The whole run on double-precision points: selection of the distinct finite points,
/// their neighbour search, and triangulate(). No PCL. pcl::ImprovedIPD calls this too.

#include <pcl_ipd/engine/triangulate.h>

#include <array>
#include <functional>
#include <utility>
#include <vector>

namespace pcl_ipd {

/// \brief The points a run can use.
struct PointSelection {
  /// Indices of the finite points that are the first of their set of identical copies (the
  /// pinned one, else the lowest index), ascending.
  std::vector<int> kept;
  std::size_t non_finite = 0; ///< not usablePosition(): NaN, infinite or beyond kMaxCoordinate
  std::size_t duplicates = 0; ///< finite points identical to a kept one
};

/// \brief Drops unusable points (see usablePosition()) and exact copies in O(n): copies must
/// go before the neighbour search, because a list crowded with them hides the real neighbours, and
/// a k-d tree over thousands of identical points answers every query by visiting all of them.
///
/// Of a set of copies, one with `pinned` non-zero (if `pinned` is given, one entry per point) is
/// kept before the others: the vertices of a given mesh.
PointSelection selectDistinctPoints(const std::vector<Eigen::Vector3d>& points,
                                    const std::vector<char>* pinned = nullptr);

/// \brief A neighbour search to use instead of the engine's own: fills `neighbours` with
/// kept.size() * stride entries, for kept point i those at [i*stride, (i+1)*stride), as indices
/// into `kept` (nearest first, -1 padded; the query itself and repeats are ignored). Returns
/// false when the run is to be cancelled.
using NeighbourSearch =
    std::function<bool(const std::vector<int>& kept, int stride, std::vector<int>& neighbours)>;

/// \brief Triangulates `points` (double coordinates up to kMaxCoordinate, at any offset: the
/// engine works relative to a robust local origin). `normals` is empty or one per point, and so is
/// `viewpoints`: where the sensor that saw each point stood (EngineInput::viewpoints). Indices in
/// the result refer to `points`; non-finite points and copies get PointState::None.
///
/// k is reduced, with a warning, when the cloud has fewer than k + 1 distinct points. Never
/// throws on its own (running out of memory is a failure like any other; exceptions thrown by
/// `search` or the callbacks pass through): a failure or cancellation is reported through
/// Result::ok, cancelled and message.
Result reconstructPoints(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Vector3d>& normals, const Parameters& params,
                         const EngineCallbacks& callbacks = {}, const NeighbourSearch& search = {});
/// \brief As above, with per-point viewpoints (empty: none).
Result reconstructPoints(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Vector3d>& normals, const Parameters& params,
                         const EngineCallbacks& callbacks, const NeighbourSearch& search,
                         const std::vector<Eigen::Vector3d>& viewpoints);

/// \brief Triangles to resume growth from, with how far they are to be trusted.
struct GivenMesh {
  /// `{triangles, trusted}` still reads as before the finished points were added.
  GivenMesh(std::vector<std::array<int, 3>> tris = {}, bool trust = false,
            std::vector<int> done = {})
      : triangles(std::move(tris)), trusted(trust), finished(std::move(done)) {}
  /// Indices into the points, each triangle counter-clockwise about its outward normal.
  std::vector<std::array<int, 3>> triangles;
  /// See EngineInput::mesh_trusted: true skips the test of the triangles against each other.
  /// A trusted mesh that closes round most of the cloud is also only loaded, and checked, where
  /// growth can change it (see resumeFromMesh()).
  bool trusted = false;
  /// See EngineInput::mesh_finished: vertices of the mesh that get no new triangle.
  std::vector<int> finished;
};

/// \brief reconstructPoints() resumed from `mesh`: triangles already made on some of `points`
/// (indices into `points`, each counter-clockwise about its outward normal). Growth continues
/// from the mesh's boundary edges into the points it does not use, and seeds new components
/// where it cannot reach; the given triangles stay as they are and come first in the result,
/// in their order (docs/algorithm.md §7). A mesh that is not an oriented edge- and
/// vertex-manifold, or has degenerate or (unless trusted) intersecting triangles, or uses points
/// that are not finite or copies of each other, is refused with Result::message and no
/// triangles.
///
/// Points the mesh closes round need no neighbour search. With a trusted mesh, the engine's own
/// search and no observer, the run is made only on the points the mesh leaves open (those it
/// does not use, and its boundary vertices), the points within a few mesh edges of them and
/// the triangles on those, when that is under 70 % of the cloud; the rest comes back as given.
/// The cost then follows what is new, not the whole cloud: 1 % new points on a 1M-point mesh
/// cost about 5 % of a full run (docs/partitioned.md). A `search` given is asked for every
/// point.
Result resumeFromMesh(const std::vector<Eigen::Vector3d>& points,
                      const std::vector<Eigen::Vector3d>& normals, const GivenMesh& mesh,
                      const Parameters& params, const EngineCallbacks& callbacks = {},
                      const NeighbourSearch& search = {});
/// \brief As above, with per-point viewpoints (empty: none).
Result resumeFromMesh(const std::vector<Eigen::Vector3d>& points,
                      const std::vector<Eigen::Vector3d>& normals, const GivenMesh& mesh,
                      const Parameters& params, const EngineCallbacks& callbacks,
                      const NeighbourSearch& search,
                      const std::vector<Eigen::Vector3d>& viewpoints);

} // namespace pcl_ipd
