#pragma once
// Spatial index of triangle bounding boxes, so that a new triangle is tested only against the
// triangles near it (integrity test, paper §III.D).
//
// A loose multi-level grid: level L has cells of base * 2^L, a triangle lives in exactly one cell
// (the one holding its box's low corner) of the finest level whose cell is at least as large as
// the box. Sparse scans (LiDAR rings, outliers) then cost a few coarse cells, not a list scan.

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl_ipd {
namespace detail {

class TriangleGrid {
public:
  /// `base` is the finest cell edge in working units; `expected` sizes the hash table.
  TriangleGrid(double base, std::size_t expected);

  void insert(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

  /// Ids of the inserted triangles whose box overlaps [lo, hi], each once, in a fixed order.
  void query(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::vector<int>& ids);

private:
  static constexpr int kLevels = 24;
  /// A filed triangle with its box in floats, rounded outwards so that it stays conservative.
  /// The box travels with the link: a query walks a cell's chain and rejects most entries on
  /// their box, so each entry should cost one cache line, not three.
  struct Node {
    int id;
    int next;
    float lo[3], hi[3];
  };
  struct Level {
    double cell = 0;
    std::vector<int> nodes; // everything at this level, for queries that span more cells
  };
  /// The bucket of the cell with Morton code `code` (mortonCode()) at `level`.
  std::size_t bucket(int level, std::uint64_t code) const;
  std::int64_t cellOf(double v, int level) const;
  inline void take(const Node& node, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                   std::vector<int>& ids);

  std::size_t mask_;
  std::vector<int> head_;
  std::vector<Node> nodes_;
  Level levels_[kLevels];
  std::vector<std::uint32_t> stamp_; // per triangle id: the query that last took it
  std::uint32_t now_ = 0;
};

} // namespace detail
} // namespace pcl_ipd
