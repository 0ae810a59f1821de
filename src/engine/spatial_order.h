#pragma once
// Working order of the points: along a Morton curve, so that points near in space are near in
// memory. The growth touches a point's neighbours, their edges and triangles at random; in input
// order (blue-noise samples, merged scans) a million-point cloud then misses the cache on nearly
// every access, and the growth runs about twice as long.

#include <pcl_ipd/engine/triangulate.h>

#include <Eigen/Core>

#include <vector>

namespace pcl_ipd {
namespace detail {

struct SpatialOrder {
  std::vector<int> order; ///< working index -> input index
  std::vector<int> rank;  ///< input index -> working index
};

/// Morton order of the points within their bounding box, ties by input index; non-finite points
/// go last, in input order.
SpatialOrder mortonOrder(const std::vector<Eigen::Vector3d>& points);

/// The input with points, lists and normals moved into working order; list entries are mapped.
EngineInput toWorkingOrder(EngineInput in, const SpatialOrder& o);

/// Maps a result computed in working order back to input indices.
void toInputOrder(Result& r, const SpatialOrder& o);

} // namespace detail
} // namespace pcl_ipd
