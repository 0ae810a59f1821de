#pragma once
// Neighbourhoods (paper §II.B): cleaned kNN lists and the normalised working coordinates.

#include <pcl_ipd/engine/triangulate.h>

#include <Eigen/Core>

#include <algorithm>
#include <vector>

namespace pcl_ipd {
namespace detail {

/// The point set as the growth sees it. Coordinates are centred on the points' per-axis median
/// and scaled so that the median nearest-neighbour spacing is 1: every tolerance below is then
/// relative to the sampling, whatever the cloud's offset, unit or outliers.
struct PreparedCloud {
  std::vector<Eigen::Vector3d> pos;
  /// Unit input normals, zero where unknown; empty when the input has none.
  std::vector<Eigen::Vector3d> normals;
  std::vector<char> usable; ///< finite and not a duplicate of another point
  /// Unoriented unit normal of the kNN plane fit, zero where the neighbourhood is not planar
  /// enough for its normal to mean anything (edges, corners, thin parts, sparse points).
  std::vector<Eigen::Vector3d> surface_normals;
  std::vector<double> reach2; ///< squared distance to the farthest of the k neighbours
  double median_reach = 0;    ///< median kNN radius, working units
  std::vector<int> knn;       ///< k entries per point, nearest first, -1 padded
  std::vector<int> knn_count;
  int k = 0;
  std::size_t usable_count = 0;
  std::size_t duplicates = 0;
  double spacing = 0; ///< median nearest-neighbour distance in input units
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();

  const int* neighbours(int p) const { return knn.data() + static_cast<std::size_t>(p) * k; }
  int neighbourCount(int p) const { return knn_count[p]; }
  /// An edge a-b is local when it is no longer than the kNN radius of one of its ends: the
  /// region growing never bridges a gap wider than its neighbourhoods (e.g. a scan's holes).
  bool local(int a, int b) const {
    return (pos[a] - pos[b]).squaredNorm() <= std::max(reach2[a], reach2[b]) * (1 + 1e-9);
  }
};

/// Builds the working cloud; sets `message` and returns false when fewer than three distinct
/// usable points remain, or when `progress` (may be empty; told stage "preparation" between
/// the passes, which take seconds on large clouds) cancels, which sets *cancelled.
bool prepareCloud(const EngineInput& input, int k, PreparedCloud& out, std::string& message,
                  const ProgressCallback& progress = {}, bool* cancelled = nullptr);

} // namespace detail
} // namespace pcl_ipd
