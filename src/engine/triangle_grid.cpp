#include "engine/triangle_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_ipd {
namespace detail {
namespace {

float down(double v) {
  const float f = static_cast<float>(v);
  return f > v ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}
float up(double v) {
  const float f = static_cast<float>(v);
  return f < v ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

} // namespace

TriangleGrid::TriangleGrid(double base, std::size_t expected) {
  std::size_t size = 1024;
  while (size < 2 * expected) size <<= 1;
  mask_ = size - 1;
  head_.assign(size, -1);
  nodes_.reserve(expected);
  boxes_.reserve(expected);
  stamp_.reserve(expected);
  levels_[0].ids.reserve(expected);
  double cell = base;
  for (Level& l : levels_) {
    l.cell = cell;
    cell *= 2;
  }
}

std::size_t TriangleGrid::bucket(int level, std::int64_t x, std::int64_t y, std::int64_t z) const {
  const std::uint64_t h = static_cast<std::uint64_t>(x) * 73856093ULL ^
                          static_cast<std::uint64_t>(y) * 19349663ULL ^
                          static_cast<std::uint64_t>(z) * 83492791ULL ^
                          static_cast<std::uint64_t>(level) * 2654435761ULL;
  return static_cast<std::size_t>((h ^ (h >> 29)) & mask_);
}

std::int64_t TriangleGrid::cellOf(double v, int level) const {
  return static_cast<std::int64_t>(std::floor(v / levels_[level].cell));
}

void TriangleGrid::insert(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c) {
  const Eigen::Vector3d lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
  if (static_cast<int>(boxes_.size()) <= id) {
    boxes_.resize(id + 1);
    stamp_.resize(id + 1, 0);
  }
  for (int d = 0; d < 3; ++d) {
    boxes_[id].lo[d] = down(lo[d]);
    boxes_[id].hi[d] = up(hi[d]);
  }
  const double extent = (hi - lo).maxCoeff();
  int level = 0;
  while (level + 1 < kLevels && levels_[level].cell < extent) ++level;
  levels_[level].ids.push_back(id);
  const std::size_t slot =
      bucket(level, cellOf(lo.x(), level), cellOf(lo.y(), level), cellOf(lo.z(), level));
  nodes_.push_back({id, head_[slot]});
  head_[slot] = static_cast<int>(nodes_.size()) - 1;
}

inline void TriangleGrid::take(int id, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                               std::vector<int>& ids) {
  if (stamp_[id] == now_) return;
  stamp_[id] = now_;
  const Box& b = boxes_[id];
  if (b.lo[0] <= hi[0] && b.lo[1] <= hi[1] && b.lo[2] <= hi[2] && b.hi[0] >= lo[0] &&
      b.hi[1] >= lo[1] && b.hi[2] >= lo[2])
    ids.push_back(id);
}

void TriangleGrid::query(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                         std::vector<int>& ids) {
  ids.clear();
  if (++now_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    now_ = 1;
  }
  for (int level = 0; level < kLevels; ++level) {
    const Level& l = levels_[level];
    if (l.ids.empty()) continue;
    // A triangle filed under cell c reaches at most one cell beyond it.
    std::int64_t c0[3], c1[3];
    double cells = 1;
    for (int d = 0; d < 3; ++d) {
      c0[d] = cellOf(lo[d] - l.cell, level);
      c1[d] = cellOf(hi[d], level);
      cells *= static_cast<double>(c1[d] - c0[d] + 1);
    }
    if (cells > static_cast<double>(l.ids.size())) {
      for (int id : l.ids) take(id, lo, hi, ids);
      continue;
    }
    for (std::int64_t x = c0[0]; x <= c1[0]; ++x)
      for (std::int64_t y = c0[1]; y <= c1[1]; ++y)
        for (std::int64_t z = c0[2]; z <= c1[2]; ++z)
          for (int n = head_[bucket(level, x, y, z)]; n != -1; n = nodes_[n].next)
            take(nodes_[n].id, lo, hi, ids);
  }
}

} // namespace detail
} // namespace pcl_ipd
