#pragma once
// Working order of the points: along a Morton curve, so that points near in space are near in
// memory. The growth touches a point's neighbours, their edges and triangles at random; in input
// order (blue-noise samples, merged scans) a million-point cloud then misses the cache on nearly
// every access, and the growth runs about twice as long.

#include <pcl_ipd/engine/triangulate.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl_ipd {
namespace detail {

struct SpatialOrder {
  std::vector<int> order; ///< working index -> input index
  std::vector<int> rank;  ///< input index -> working index
};

/// The low 21 bits of v, spread to every third bit: one coordinate's share of a Morton code.
inline std::uint64_t mortonSpread(std::uint64_t v) {
  v &= 0x1FFFFF;
  v = (v | v << 32) & 0x1F00000000FFFFULL;
  v = (v | v << 16) & 0x1F0000FF0000FFULL;
  v = (v | v << 8) & 0x100F00F00F00F00FULL;
  v = (v | v << 4) & 0x10C30C30C30C30C3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

/// The Morton code of a cell from the low 21 bits of each of its coordinates: cells near each
/// other get codes near each other.
inline std::uint64_t mortonCode(std::uint64_t x, std::uint64_t y, std::uint64_t z) {
  return mortonSpread(x) | mortonSpread(y) << 1 | mortonSpread(z) << 2;
}

/// Morton order of the points within their bounding box, ties by input index; non-finite points
/// go last, in input order.
SpatialOrder mortonOrder(const std::vector<Eigen::Vector3d>& points);

/// The input with points, lists and normals moved into working order; list entries are mapped.
EngineInput toWorkingOrder(EngineInput in, const SpatialOrder& o);

/// Maps a result computed in working order back to input indices.
void toInputOrder(Result& r, const SpatialOrder& o);

} // namespace detail
} // namespace pcl_ipd
