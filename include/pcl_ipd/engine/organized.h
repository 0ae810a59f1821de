#pragma once
/// \file organized.h
/// \brief Organized clouds (RGB-D frames, range images) meshed on their pixel grid: the
/// neighbours come from the image, not from a search, and the mesh keeps every guarantee of the
/// grown one (docs/algorithm.md §10). No PCL.

#include <pcl_ipd/engine/triangulate.h>

#include <Eigen/Geometry>

#include <vector>

namespace pcl_ipd {

/// \brief An image of points: pixel (column u, row v) is points[v * width + u].
struct GridInput {
  int width = 0;
  int height = 0;
  /// width * height positions; a pixel without a return holds a non-finite one.
  std::vector<Eigen::Vector3d> points;
  /// The sensor's pose in the points' frame (pcl::PointCloud::sensor_origin_ and
  /// sensor_orientation_): its rays start at the origin, and its axes are the columns of the
  /// rotation.
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();
  Eigen::Quaterniond sensor_orientation = Eigen::Quaterniond::Identity();
};

/// \brief Meshes an image of points on its grid. Each cell of four neighbouring pixels gives up
/// to two triangles. A triangle is made only if its edges do not run along the sensor's rays
/// (Parameters::min_view_angle) nor exceed Parameters::max_edge_length, and its smallest angle
/// is at least Parameters::min_triangle_angle; that keeps triangles off depth discontinuities.
/// Where that leaves two fans at a vertex, the smaller go. Small holes are closed with
/// triangles that pass the same test (Parameters::max_hole_edges).
///
/// First the camera model is found from the points: a pinhole (x/z and y/z of each column and
/// row constant) or a spherical range image (azimuth and elevation). Points too far from their
/// pixel's ray are left out (Result::off_grid): only then is the grid, seen from the sensor, a
/// chart in which no two triangles overlap, so that the mesh is free of self-intersections by
/// construction. When the points follow neither model (more than 2 % off the grid, e.g. a cloud
/// moved after capture without its sensor pose), Result::ok is false, with the reason in
/// Result::message, and nothing is made. Triangles face the sensor; indices are pixels.
Result triangulateGrid(const GridInput& input, const Parameters& params,
                       const EngineCallbacks& callbacks = {});

} // namespace pcl_ipd
