#include "engine/triangle_grid.h"

#include "engine/spatial_order.h"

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

// The bits of a Morton code that belong to each axis.
constexpr std::uint64_t kAxisBits[3] = {0x1249249249249249ULL, 0x1249249249249249ULL << 1,
                                        0x1249249249249249ULL << 2};

// The next cell's bits along axis d, from the current one's: adding one to that axis's share of
// the code alone (the other bits filled so that the carry runs through them).
std::uint64_t step(std::uint64_t bits, int d) {
  return ((bits | ~kAxisBits[d]) + 1) & kAxisBits[d];
}

} // namespace

TriangleGrid::TriangleGrid(double base, std::size_t expected) {
  std::size_t size = 1024;
  while (size < 2 * expected) size <<= 1;
  mask_ = size - 1;
  head_.assign(size, -1);
  nodes_.reserve(expected);
  stamp_.reserve(expected);
  levels_[0].nodes.reserve(expected);
  double cell = base;
  for (Level& l : levels_) {
    l.cell = cell;
    cell *= 2;
  }
}

// Cells near each other share cache lines: the buckets of each block of 4 x 4 x 4 cells (64
// consecutive Morton codes) lie together, so that the cells of a query, and those the growing
// front fills one after the other, cost a few misses, not one each (a hash that scattered them
// took half the run's time in the join of blocks). The blocks themselves are hashed: with the
// code's low bits alone, a plane along two axes (a wall, a floor, a cube's face) would fill a
// fraction of the table, in long chains. Each level hashes apart.
std::size_t TriangleGrid::bucket(int level, std::uint64_t code) const {
  constexpr int kBlockBits = 6;
  std::uint64_t h =
      ((code >> kBlockBits) + static_cast<std::uint64_t>(level) * 0x632BE59BD9B4E019ULL) *
      0x9E3779B97F4A7C15ULL;
  h ^= h >> 29;
  return static_cast<std::size_t>((h << kBlockBits | (code & ((1u << kBlockBits) - 1))) & mask_);
}

std::int64_t TriangleGrid::cellOf(double v, int level) const {
  return static_cast<std::int64_t>(std::floor(v / levels_[level].cell));
}

void TriangleGrid::insert(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c) {
  const Eigen::Vector3d lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
  if (static_cast<int>(stamp_.size()) <= id) stamp_.resize(id + 1, 0);
  const double extent = (hi - lo).maxCoeff();
  int level = 0;
  while (level + 1 < kLevels && levels_[level].cell < extent) ++level;
  const std::size_t slot =
      bucket(level, mortonCode(static_cast<std::uint64_t>(cellOf(lo.x(), level)),
                               static_cast<std::uint64_t>(cellOf(lo.y(), level)),
                               static_cast<std::uint64_t>(cellOf(lo.z(), level))));
  Node node;
  node.id = id;
  node.next = head_[slot];
  for (int d = 0; d < 3; ++d) {
    node.lo[d] = down(lo[d]);
    node.hi[d] = up(hi[d]);
  }
  head_[slot] = static_cast<int>(nodes_.size());
  levels_[level].nodes.push_back(head_[slot]);
  nodes_.push_back(node);
}

inline void TriangleGrid::take(const Node& b, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                               std::vector<int>& ids) {
  if (!(b.lo[0] <= hi[0] && b.lo[1] <= hi[1] && b.lo[2] <= hi[2] && b.hi[0] >= lo[0] &&
        b.hi[1] >= lo[1] && b.hi[2] >= lo[2]))
    return;
  // Two cells of one query can share a bucket, and so a chain.
  if (stamp_[b.id] == now_) return;
  stamp_[b.id] = now_;
  ids.push_back(b.id);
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
    if (l.nodes.empty()) continue;
    // A triangle filed under cell c reaches at most one cell beyond it.
    std::int64_t c0[3], c1[3];
    double cells = 1;
    for (int d = 0; d < 3; ++d) {
      c0[d] = cellOf(lo[d] - l.cell, level);
      c1[d] = cellOf(hi[d], level);
      cells *= static_cast<double>(c1[d] - c0[d] + 1);
    }
    if (cells > static_cast<double>(l.nodes.size())) {
      for (int n : l.nodes) take(nodes_[n], lo, hi, ids);
      continue;
    }
    std::uint64_t bx = mortonSpread(static_cast<std::uint64_t>(c0[0]));
    for (std::int64_t x = c0[0]; x <= c1[0]; ++x, bx = step(bx, 0)) {
      std::uint64_t by = mortonSpread(static_cast<std::uint64_t>(c0[1])) << 1;
      for (std::int64_t y = c0[1]; y <= c1[1]; ++y, by = step(by, 1)) {
        std::uint64_t bz = mortonSpread(static_cast<std::uint64_t>(c0[2])) << 2;
        for (std::int64_t z = c0[2]; z <= c1[2]; ++z, bz = step(bz, 2))
          for (int n = head_[bucket(level, bx | by | bz)]; n != -1; n = nodes_[n].next)
            take(nodes_[n], lo, hi, ids);
      }
    }
  }
}

} // namespace detail
} // namespace pcl_ipd
