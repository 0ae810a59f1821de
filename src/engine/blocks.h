#pragma once
// Partitioned growth (docs/algorithm.md §8): the working (Morton) order cut into blocks, each
// grown on its own and in parallel, their meshes oriented alike and joined by growth resumed
// from them.

#include "engine/mesh_state.h"
#include "engine/neighbourhood.h"

#include <pcl_ipd/engine/triangulate.h>

#include <vector>

namespace pcl_ipd {
namespace detail {

/// The blocks' meshes, as one mesh for Grower::adopt().
struct BlockMeshes {
  /// In working indices, block by block. An oriented edge- and vertex-manifold mesh; patches
  /// (connected pieces) that the data joins face the same way.
  std::vector<Triangle> triangles;
  /// Per triangle: whether it lies where another block's triangles lie too, and so must be
  /// tested against them (a block's own triangles were tested against each other as they
  /// were made).
  std::vector<char> contested;
  bool cancelled = false;
};

/// Where each block starts in the working order, and the end: as many blocks as `block_points`
/// goes into the usable points, rounded, of equal counts. A single block for clouds of fewer
/// than 1.5 times that, or when block_points is 0. Depends on the data alone, never on the
/// thread count.
std::vector<int> planBlocks(const PreparedCloud& cloud, int block_points);

/// Grows the core points of every block (those whose whole list lies in the block) on its own:
/// in parallel, unless an observer is given, which then sees every block grown in turn. Every
/// block's growth depends on its points alone, so the result does not depend on the thread
/// count. Progress is reported from the calling thread; a cancel stops every block.
BlockMeshes growBlocks(const PreparedCloud& cloud, const std::vector<int>& starts,
                       const Parameters& params, const EngineCallbacks& callbacks);

/// Takes the triangles with ids in `drop` out of `mesh`, and then, at every vertex left with
/// more than one fan, the triangles of all but its largest fan, until every vertex has one (so
/// that the rest is vertex-manifold again).
void dropTriangles(BlockMeshes& mesh, const std::vector<int>& drop, int vertex_count,
                   GrowthObserver* observer);

} // namespace detail
} // namespace pcl_ipd
