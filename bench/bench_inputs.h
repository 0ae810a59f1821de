#pragma once
/// \file bench_inputs.h
/// \brief The benchmark's inputs: seeded samples of the test shapes, and the shipped data files,
/// each with the ground truth the quality numbers are measured against where one exists.

#include "support/shapes.h"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace pcl_ipd_bench {

struct Input {
  std::string name;   ///< row label, e.g. "sphere 100k σ0.1" or "fandisk.off"
  std::string family; ///< shape name or file name: groups rows in the report and the plot
  bool sampled = false;
  std::size_t requested = 0; ///< sampled: the point count asked of the sampler
  double noise = 0;          ///< sampled: Gaussian sigma along the normal, in mean spacings
  /// Rounded to float, as the PCL methods see them, so every method meshes the same positions.
  std::vector<Eigen::Vector3d> points;
  double spacing = 0;      ///< mean nearest-neighbour distance of points
  std::size_t dropped = 0; ///< non-finite points left out when loading
  std::string truth;       ///< what distance measures to, empty when there is no ground truth
  std::function<double(const Eigen::Vector3d&)> distance;         ///< to the truth, may be empty
  std::function<Eigen::Vector3d(const Eigen::Vector3d&)> outward; ///< may be empty
  /// Topology of the truth, where known: handles summed over components, and components.
  /// For a file's mesh they are counted on it; -1 where there is no truth.
  int truth_genus = -1;
  int truth_components = -1;
  /// One scan seen from `sensor` (isScanFile()): ipd-sensor runs on it, and every method's back
  /// faces are counted.
  bool scan = false;
  Eigen::Vector3d sensor = Eigen::Vector3d::Zero();
};

/// Whether a shipped file (by base name) is one scan seen from its PCD VIEWPOINT: the LiDAR
/// sweeps and the Kinect frame, not the merged or resampled ones.
bool isScanFile(const std::string& base_name);

/// Seeds of the samples and of their noise: fixed, so every run meshes the same points.
constexpr std::uint64_t kSampleSeed = 1;
constexpr std::uint64_t kNoiseSeed = 2;

/// The shapes a sampler exists for, see test/support/shapes.h.
std::vector<std::string> knownShapes();

/// The noise-free sample of shape (a name from knownShapes()) with about n points. It costs about
/// 1 s per 100k points, so it is made once and shared by the noise levels.
pcl_ipd_test::Sample sampleShape(const std::string& shape, std::size_t n,
                                 pcl_ipd_test::Sampling mode);
/// A copy of clean with noise added (none for noise 0); requested is the n it was sampled with.
Input makeShapeInput(const pcl_ipd_test::Sample& clean, std::size_t requested, double noise);

/// "10k", "1M", "2500": how sizes appear in labels and options.
std::string sizeLabel(std::size_t n);

/// Loads a .ply or .off (points are the vertices; the faces, if any, are the ground truth) or a
/// .pcd (no ground truth). Returns an empty string on success, else what went wrong.
std::string loadFileInput(const std::string& path, Input& input);

/// The data the project ships, as paths below the source tree.
std::vector<std::string> shippedFiles();

} // namespace pcl_ipd_bench
