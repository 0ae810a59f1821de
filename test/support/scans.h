// Simulated organized scans with ground truth: a depth camera and a spinning LiDAR looking at a
// scene of simple solids, by ray casting. Each pixel knows which solid it hit, so a test can tell
// a triangle across a depth discontinuity (between two solids that do not touch) from one on a
// surface.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl_ipd_test {

struct ImageScan {
  int width = 0, height = 0;
  /// Row-major, width * height; NaN where the ray hit nothing or the return was dropped.
  std::vector<Eigen::Vector3d> points;
  /// Per pixel, the solid hit (-1 for none); see floating().
  std::vector<int> solid;
  /// True for solids that touch no other: a triangle joining one to another solid crosses a
  /// depth discontinuity.
  std::vector<bool> floating;
};

/// What can go wrong in a scan.
struct ScanFaults {
  double range_noise = 0.0;   ///< standard deviation of the range error, as a fraction of the range
  double dropout = 0.0;       ///< fraction of returns lost at random
  double lateral_noise = 0.0; ///< standard deviation of a sideways error, in pixels
};

/// A pinhole depth camera at the origin looking along +z (x right, y down, 60 degrees across),
/// width x height pixels, at a wall, a floor that meets it, and a floating sphere and box.
ImageScan depthCameraScan(int width, int height, std::uint64_t seed, const ScanFaults& faults = {});

/// A spinning LiDAR at the origin: `rings` rows of elevations -25..+5 degrees and `columns`
/// azimuths over a full turn, in a walled yard with a floor, a floating sphere and a floating
/// box. Rays that leave the yard upwards hit nothing.
ImageScan lidarRangeImage(int rings, int columns, std::uint64_t seed,
                          const ScanFaults& faults = {});

} // namespace pcl_ipd_test
