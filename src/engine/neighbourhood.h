#pragma once
// Neighbourhoods (paper §II.B): cleaned kNN lists and the normalised working coordinates.

#include <pcl_ipd/engine/triangulate.h>

#include <Eigen/Core>

#include <algorithm>
#include <utility>
#include <vector>

namespace pcl_ipd {
namespace detail {

/// See PreparedCloud::acrossSheets.
constexpr double kAcrossShare = 0.75;
/// A scan's triangle faces away from its sensors when PreparedCloud::sensorCosine is below
/// minus this: a back face, which growth never makes.
/// Measured on the bundled LiDAR sweeps with their sensor (docs/algorithm.md §6): 0.2 to 0.4
/// all leave under 3 % of triangles facing away; 0.3 keeps their holes and components lowest.
constexpr double kBackFace = 0.3;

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
  /// Offset along its plane normal from a point to the nearest point of a second sheet within
  /// its neighbourhood (a plate's other face, a surface close by), whose points its list no
  /// longer holds; 0 where there is none.
  std::vector<float> sheet_gap;
  /// Own-sheet plane normals of the points with a sheet gap, sorted by index: for those whose
  /// surface normal is unknown (where the sheets meet, or a split point whose refit fails).
  std::vector<std::pair<int, Eigen::Vector3f>> sheet_planes;
  double median_reach = 0; ///< median kNN radius, working units
  std::vector<int> knn;    ///< k entries per point, nearest first, -1 padded
  std::vector<int> knn_count;
  int k = 0;
  std::size_t usable_count = 0;
  std::size_t duplicates = 0;
  double spacing = 0; ///< median nearest-neighbour distance in input units
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  /// Parameters::viewpoint in working units, when it is used.
  bool has_viewpoint = false;
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  /// EngineInput::viewpoints in working units, NaN where unusable; empty when none were given.
  std::vector<Eigen::Vector3d> viewpoints;
  /// Parameters::outward_centre in working units, when it is used.
  bool has_outward_centre = false;
  Eigen::Vector3d outward_centre = Eigen::Vector3d::Zero();

  /// Whether the points have a sensor: Parameters::viewpoint, or some of their own.
  bool hasSensors() const { return has_viewpoint || !viewpoints.empty(); }
  /// The cosine between the normal of (a, b, c) and the mean direction from its centre to the
  /// sensors that saw its vertices (each its own viewpoint, else the scan's; a vertex without
  /// one left out), in `cosine`; false when no vertex has a sensor, or they cancel out. What a
  /// scan's seeds face, and what the back-face rule and the facing votes judge
  /// (docs/algorithm.md §4 rule 10, §6).
  bool sensorCosine(int a, int b, int c, double& cosine) const;
  /// What triangle (a, b, c) says of the way its component faces its sensors: its area times
  /// sensorCosine() where that is beyond kBackFace either way, else 0. Grazing triangles say
  /// nothing, and growth leaves some just under the limit, whose area could outvote the rest.
  double sensorVote(int a, int b, int c) const;

  const int* neighbours(int p) const { return knn.data() + static_cast<std::size_t>(p) * k; }
  int neighbourCount(int p) const { return knn_count[p]; }
  /// An edge a-b is local when it is no longer than the kNN radius of one of its ends: the
  /// region growing never bridges a gap wider than its neighbourhoods (e.g. a scan's holes).
  bool local(int a, int b) const {
    return (pos[a] - pos[b]).squaredNorm() <= std::max(reach2[a], reach2[b]) * (1 + 1e-9);
  }
  /// An edge a-b joins two sheets when, from an end with a second sheet near it and a plane,
  /// the other end lies more than kAcrossShare of the gap off that plane: it would cut through
  /// a plate from face to face. (An edge round the plate's rim reaches half the gap.)
  bool acrossSheets(int a, int b) const {
    const auto off = [&](int from, int to) {
      if (!(sheet_gap[from] > 0)) return false;
      const Eigen::Vector3d n = sheetNormal(from);
      return n.squaredNorm() > 0 &&
             std::abs((pos[to] - pos[from]).dot(n)) > kAcrossShare * sheet_gap[from];
    };
    return off(a, b) || off(b, a);
  }
  /// The plane normal of the sheet a point lies on: its surface normal, or for a point where
  /// two sheets meet (which has none) its own sheet's, if known; zero otherwise.
  Eigen::Vector3d sheetNormal(int p) const {
    if (surface_normals[p].squaredNorm() > 0) return surface_normals[p];
    const auto it = std::lower_bound(
        sheet_planes.begin(), sheet_planes.end(), p,
        [](const std::pair<int, Eigen::Vector3f>& e, int q) { return e.first < q; });
    if (it == sheet_planes.end() || it->first != p) return Eigen::Vector3d::Zero();
    return it->second.cast<double>();
  }
};

/// Surface variation lambda0 / (lambda0 + lambda1 + lambda2) below which a neighbourhood counts
/// as planar: a noisy plane scores ~0.01, a cube edge ~0.06 and beyond.
constexpr double kPlanarVariation = 0.05;
/// Surface variation up to which a neighbourhood that is not planar still has a plane its fans
/// are flat over (Grower::firstPass): a crease's bisector, a corner's. Beyond it the points wrap
/// round a thin ridge or a tip, whose fitted plane is the sheets' own. Chosen on the bench
/// inputs: 0.1-0.3 all keep the blue-noise cube's faces outward; 0.15 lost least elsewhere.
constexpr double kCreaseVariation = 0.15;
/// A kNN list whose second variance is below this share of the largest lies along a line.
constexpr double kLinearShare = 0.05;

/// The least-squares plane through p and the points ids[0..count).
struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero(); ///< unit; zero when the points coincide
  Eigen::Vector3d line = Eigen::Vector3d::Zero();   ///< zero unless linear (kLinearShare)
  double variation = 1;                             ///< surface variation, as kPlanarVariation
  bool planar() const { return variation <= kPlanarVariation; }
};
PlaneFit planeThrough(const PreparedCloud& c, int p, const int* ids, int count);
/// The plane through p and its kNN list; no plane (not planar, no normal) for fewer than 5.
PlaneFit listPlane(const PreparedCloud& c, int p);

/// Whether directions in a plane (none zero) leave an empty sector wider than the angle whose
/// cosine is `cos_limit` (at most 180 degrees). `dirs` is sorted in place.
bool emptySectorWider(std::vector<std::pair<double, Eigen::Vector2d>>& dirs, double cos_limit);

/// Cuts the kNN lists of points whose list spans two close parallel sheets (a thin plate, two
/// surfaces a few spacings apart) down to the point's own sheet, refilled from a wider search;
/// only points with no surface normal and no line (`lines`, as from the plane fit) are judged.
/// Sets sheet_gap and sheet_planes. Returns the points whose lists were cut, whose plane fits
/// the caller must redo.
std::vector<int> separateSheets(PreparedCloud& c, const std::vector<Eigen::Vector3d>& lines);

/// Leaves `points` out of the cloud: no longer usable, and gone from every list.
void dropPoints(PreparedCloud& c, const std::vector<int>& points);

/// Builds the working cloud; sets `message` and returns false when fewer than three distinct
/// usable points remain, or when `progress` (may be empty; told stage "preparation" between
/// the passes, which take seconds on large clouds) cancels, which sets *cancelled.
bool prepareCloud(const EngineInput& input, int k, PreparedCloud& out, std::string& message,
                  const ProgressCallback& progress = {}, bool* cancelled = nullptr);

} // namespace detail
} // namespace pcl_ipd
