#pragma once
// The camera model of an organized cloud, found from its points, and which points lie on the
// grid it implies (docs/algorithm.md §10).

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

namespace pcl_ipd {
namespace detail {

/// Where the pixels of an image of points look, and which points are where their pixel says.
struct GridChart {
  const char* projection = ""; ///< "pinhole" or "spherical"
  /// Per pixel: usable, and close enough to its pixel's ray for the no-overlap argument.
  std::vector<char> on_grid;
  /// Chart coordinates of an on-grid pixel at sensor-frame position `q` in column `u`, in units
  /// of the median column and row steps, for the hole filler's geometry.
  Eigen::Vector2d at(const Eigen::Vector3d& q, int u) const;
  /// Sign of det(p, q, r) (sensor frame) of a triangle whose pixels run counter-clockwise in
  /// (column, row) order, when it is not folded over in the chart.
  int lattice_sign = 1;
  /// +1 when `chart` turns the same way as (column, row) order, else -1.
  int chart_sign = 1;
  std::size_t usable = 0;   ///< finite pixels
  std::size_t off_grid = 0; ///< usable pixels not on the grid

  // The model, for at(): projection, side of a pinhole, column values and the median steps.
  bool spherical = false;
  int side = 1;
  std::vector<double> columns;
  double column_step = 1, row_step = 1;
};

/// Fits a pinhole, else a spherical model to the pixels' sensor-frame positions `q` (a
/// width x height image, non-finite where there is no return). False, with the reason in `why`,
/// when more than `max_off_fraction` of the usable points lie off either model's grid.
bool fitChart(const std::vector<Eigen::Vector3d>& q, int width, int height, double max_off_fraction,
              GridChart& chart, std::string& why);

} // namespace detail
} // namespace pcl_ipd
