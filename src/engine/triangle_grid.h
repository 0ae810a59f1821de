#pragma once
// Spatial hash of triangle bounding boxes, so that a new triangle is tested only against the
// triangles near it (integrity test, paper §III.D).

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl_ipd {
namespace detail {

class TriangleGrid {
public:
  /// `cell` is the cell edge in working units; `expected` sizes the hash table.
  TriangleGrid(double cell, std::size_t expected);

  void insert(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

  /// Ids of the inserted triangles whose box overlaps [lo, hi], each once, in a fixed order.
  void query(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::vector<int>& ids);

private:
  struct Node {
    int id;
    int next;
  };
  std::size_t bucket(std::int64_t x, std::int64_t y, std::int64_t z) const;
  Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const;

  double inv_cell_;
  std::size_t mask_;
  std::vector<int> head_;
  std::vector<Node> nodes_;
  std::vector<Eigen::Vector3d> lo_, hi_; // per triangle id
  std::vector<int> big_; // spanning too many cells to hash; always tested
  std::vector<std::uint32_t> stamp_;
  std::uint32_t now_ = 0;
};

} // namespace detail
} // namespace pcl_ipd
