#pragma once
// Boundary loops of the finished front, and closing of small ones (docs/algorithm.md §6; the
// paper leaves holes open).

#include "engine/grower.h"

#include <vector>

namespace pcl_ipd {
namespace detail {

/// Every front loop, each ordered along the front (v[a] -> v[a+1]), starting at its lowest index.
std::vector<std::vector<int>> frontLoops(const MeshState& mesh);

/// Closes loops of at most `max_edges` edges where a triangulation obeys the rule every
/// triangle obeys (Grower::admissible); returns how many loops were closed.
std::size_t fillSmallHoles(Grower& grower, int max_edges);

/// Puts each point the growth left free into the triangle it lies over (near that triangle's
/// plane), by splitting that triangle into three, or the edge the point lies near and both its
/// triangles into four, where the new triangles obey the same rule; returns how many went in.
std::size_t insertFreePoints(Grower& grower);

/// The free points that lie over the mesh's fixed triangles (a given mesh, docs/algorithm.md
/// §7), as near their planes as insertFreePoints() asks: a scan added to a mesh sees surface
/// the mesh already holds, and meshing those points again would only make slivers in its gaps.
std::vector<int> pointsOnFixedMesh(const Grower& grower);

} // namespace detail
} // namespace pcl_ipd
