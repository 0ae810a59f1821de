#pragma once
// Small holes of a grid mesh, closed in the sensor's chart (docs/algorithm.md §10).

#include "engine/grid_chart.h"
#include "engine/grid_mesh.h"

#include <array>
#include <vector>

namespace pcl_ipd {
namespace detail {

/// The boundary loops of `mesh`, each along the front direction of the (column, row)
/// orientation (the triangles still missing on its edges would run counter-clockwise), and
/// which pixels have triangles (`used`).
std::vector<std::vector<int>> gridLoops(const GridMesh& mesh, std::vector<char>& used);

/// Closes the loops of `loops` (from gridLoops(), with its `used`) with at most `max_edges`
/// edges that bound a hole (not the outside of a part) holding no vertex of the mesh, by ear
/// clipping in the chart with triangles that `rule` admits. A closed loop is taken out of `loops`.
/// Returns the new triangles, counter-clockwise in (column, row) order.
std::vector<std::array<int, 3>> closeGridHoles(const std::vector<Eigen::Vector3d>& q,
                                               const GridChart& chart, const GridTriangleRule& rule,
                                               const GridMesh& mesh, const std::vector<char>& used,
                                               int max_edges, std::vector<std::vector<int>>& loops);

} // namespace detail
} // namespace pcl_ipd
