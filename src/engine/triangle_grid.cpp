#include "engine/triangle_grid.h"

#include <cmath>

namespace pcl_ipd {
namespace detail {
namespace {
constexpr int kMaxSpan = 16;
}

TriangleGrid::TriangleGrid(double cell, std::size_t expected) : inv_cell_(1.0 / cell) {
  std::size_t size = 1024;
  while (size < 4 * expected) size <<= 1;
  mask_ = size - 1;
  head_.assign(size, -1);
}

std::size_t TriangleGrid::bucket(std::int64_t x, std::int64_t y, std::int64_t z) const {
  const std::uint64_t h = static_cast<std::uint64_t>(x) * 73856093ULL ^
                          static_cast<std::uint64_t>(y) * 19349663ULL ^
                          static_cast<std::uint64_t>(z) * 83492791ULL;
  return static_cast<std::size_t>((h ^ (h >> 29)) & mask_);
}

Eigen::Vector3i TriangleGrid::cellOf(const Eigen::Vector3d& p) const {
  return Eigen::Vector3i(static_cast<int>(std::floor(p.x() * inv_cell_)),
                         static_cast<int>(std::floor(p.y() * inv_cell_)),
                         static_cast<int>(std::floor(p.z() * inv_cell_)));
}

void TriangleGrid::insert(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c) {
  const Eigen::Vector3d lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
  if (static_cast<int>(lo_.size()) <= id) {
    lo_.resize(id + 1);
    hi_.resize(id + 1);
    stamp_.resize(id + 1, 0);
  }
  lo_[id] = lo;
  hi_[id] = hi;
  const Eigen::Vector3i c0 = cellOf(lo), c1 = cellOf(hi);
  // Long triangles (outliers, sparse regions) would fill the table; a list keeps them cheap.
  if ((c1 - c0).maxCoeff() > kMaxSpan) {
    big_.push_back(id);
    return;
  }
  for (int x = c0.x(); x <= c1.x(); ++x)
    for (int y = c0.y(); y <= c1.y(); ++y)
      for (int z = c0.z(); z <= c1.z(); ++z) {
        const std::size_t b = bucket(x, y, z);
        nodes_.push_back({id, head_[b]});
        head_[b] = static_cast<int>(nodes_.size()) - 1;
      }
}

void TriangleGrid::query(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                         std::vector<int>& ids) {
  ids.clear();
  if (++now_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    now_ = 1;
  }
  const auto take = [&](int id) {
    if (stamp_[id] == now_) return;
    stamp_[id] = now_;
    if ((lo_[id].array() <= hi.array()).all() && (hi_[id].array() >= lo.array()).all())
      ids.push_back(id);
  };
  Eigen::Vector3i c0 = cellOf(lo), c1 = cellOf(hi);
  // A huge query box visits every cell it spans; clamp it to the big-triangle path instead.
  if ((c1 - c0).maxCoeff() > kMaxSpan) {
    for (std::size_t id = 0; id < lo_.size(); ++id) take(static_cast<int>(id));
    return;
  }
  for (int id : big_) take(id);
  for (int x = c0.x(); x <= c1.x(); ++x)
    for (int y = c0.y(); y <= c1.y(); ++y)
      for (int z = c0.z(); z <= c1.z(); ++z)
        for (int n = head_[bucket(x, y, z)]; n != -1; n = nodes_[n].next) take(nodes_[n].id);
}

} // namespace detail
} // namespace pcl_ipd
