#pragma once
/// \file mesh_distance.h
/// \brief Distance from points to a fixed triangle mesh, the ground truth of the file inputs.

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <vector>

namespace pcl_ipd_bench {

/// Unsigned point-to-mesh distance through a uniform grid of triangle bounding boxes. Queries
/// search rings of cells outwards from the query's cell and stop once no unvisited cell can hold
/// anything closer, so the answer is exact (up to rounding) wherever the query lies.
class MeshDistance {
public:
  MeshDistance(std::vector<Eigen::Vector3d> vertices, std::vector<std::array<int, 3>> triangles);

  /// Infinity when the mesh has no valid triangle. Not thread-safe (a per-query visit stamp).
  double operator()(const Eigen::Vector3d& p) const;
  /// The unit normal (right-hand rule) of the triangle nearest to p: the truth's outward side
  /// where the file's mesh is oriented outward. Zero when the mesh has no valid triangle.
  Eigen::Vector3d nearestNormal(const Eigen::Vector3d& p) const;

  std::size_t triangleCount() const { return triangles_.size(); }

private:
  /// Squared distance to the nearest triangle, whose index goes to `nearest` (-1: none).
  double nearestSquared(const Eigen::Vector3d& p, int& nearest) const;
  Eigen::Array3i cellOf(const Eigen::Vector3d& p) const;
  std::size_t cellIndex(const Eigen::Array3i& c) const {
    return (static_cast<std::size_t>(c.z()) * dims_.y() + c.y()) * dims_.x() + c.x();
  }

  std::vector<Eigen::Vector3d> vertices_;
  std::vector<std::array<int, 3>> triangles_; ///< only those with valid, distinct indices
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double cell_ = 1;
  Eigen::Array3i dims_ = Eigen::Array3i::Ones();
  std::vector<std::size_t> cell_start_; ///< CSR offsets into cell_triangles_, one per cell + 1
  std::vector<int> cell_triangles_;
  mutable std::vector<std::size_t> stamp_; ///< last query that measured each triangle
  mutable std::size_t query_ = 0;
};

/// Squared distance from p to the triangle (a, b, c), degenerate triangles included.
double pointTriangleDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c);

} // namespace pcl_ipd_bench
