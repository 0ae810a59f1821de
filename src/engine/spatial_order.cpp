#include "engine/spatial_order.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

namespace pcl_ipd {
namespace detail {

SpatialOrder mortonOrder(const std::vector<Eigen::Vector3d>& points) {
  const int n = static_cast<int>(points.size());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  for (const Eigen::Vector3d& p : points)
    if (usablePosition(p)) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  const double extent = (hi - lo).maxCoeff();
  const double scale = extent > 0 ? (0x1FFFFF / extent) : 0.0;
  std::vector<std::pair<std::uint64_t, int>> keys(n);
  for (int p = 0; p < n; ++p) {
    std::uint64_t code = std::numeric_limits<std::uint64_t>::max();
    if (usablePosition(points[p])) {
      const Eigen::Vector3d q = (points[p] - lo) * scale;
      code = mortonCode(static_cast<std::uint64_t>(q.x()), static_cast<std::uint64_t>(q.y()),
                        static_cast<std::uint64_t>(q.z()));
    }
    keys[p] = {code, p};
  }
  std::sort(keys.begin(), keys.end());
  SpatialOrder o;
  o.order.resize(n);
  o.rank.resize(n);
  for (int w = 0; w < n; ++w) {
    o.order[w] = keys[w].second;
    o.rank[keys[w].second] = w;
  }
  return o;
}

EngineInput toWorkingOrder(EngineInput in, const SpatialOrder& o) {
  const int n = static_cast<int>(o.order.size());
  const std::size_t stride = static_cast<std::size_t>(std::max(in.stride, 0));
  EngineInput w;
  w.stride = in.stride;
  w.points.resize(n);
  for (int p = 0; p < n; ++p) w.points[p] = in.points[o.order[p]];
  in.points = {};
  if (in.normals.size() == static_cast<std::size_t>(n)) {
    w.normals.resize(n);
    for (int p = 0; p < n; ++p) w.normals[p] = in.normals[o.order[p]];
  }
  in.normals = {};
  if (in.viewpoints.size() == static_cast<std::size_t>(n)) {
    w.viewpoints.resize(n);
    for (int p = 0; p < n; ++p) w.viewpoints[p] = in.viewpoints[o.order[p]];
  }
  in.viewpoints = {};
  w.neighbours.resize(static_cast<std::size_t>(n) * stride);
  // Reads scattered over the whole table: at a million points the threads share the wait.
#ifdef _OPENMP
#pragma omp parallel for schedule(static)
#endif
  for (int p = 0; p < n; ++p) {
    const int* src = in.neighbours.data() + static_cast<std::size_t>(o.order[p]) * stride;
    int* dst = w.neighbours.data() + static_cast<std::size_t>(p) * stride;
    for (std::size_t e = 0; e < stride; ++e)
      dst[e] = src[e] >= 0 && src[e] < n ? o.rank[src[e]] : -1;
  }
  // Out-of-range indices become -1, for the engine to report.
  w.mesh = std::move(in.mesh);
  w.mesh_trusted = in.mesh_trusted;
  for (auto& t : w.mesh)
    for (int& v : t) v = v >= 0 && v < n ? o.rank[v] : -1;
  w.mesh_finished = std::move(in.mesh_finished);
  for (int& v : w.mesh_finished) v = v >= 0 && v < n ? o.rank[v] : -1;
  return w;
}

void toInputOrder(Result& r, const SpatialOrder& o) {
  const int n = static_cast<int>(o.order.size());
  for (auto& t : r.triangles)
    for (int& v : t) v = o.order[v];
  for (auto& loop : r.boundary_loops)
    for (int& v : loop) v = o.order[v];
  if (static_cast<int>(r.states.size()) == n) {
    std::vector<PointState> states(n);
    for (int p = 0; p < n; ++p) states[o.order[p]] = r.states[p];
    r.states = std::move(states);
  }
  if (static_cast<int>(r.part_ids.size()) == n) {
    std::vector<int> parts(n);
    for (int p = 0; p < n; ++p) parts[o.order[p]] = r.part_ids[p];
    r.part_ids = std::move(parts);
  }
}

} // namespace detail
} // namespace pcl_ipd
