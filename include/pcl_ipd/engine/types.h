#pragma once
/// \file types.h
/// \brief Parameters, results and callbacks of the improved IPD engine (no PCL types here).

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace pcl_ipd {

/// \brief How candidates of an active edge are ranked.
enum class EnergyMode : std::uint8_t {
  /// Seed paper eq. (8): E' = S * 4 cot(angle at the candidate). Prefers obtuse candidates.
  Literal = 0,
  /// E' with cot(angle/2): positive, keeps "minimum length" for obtuse candidates too.
  HalfAngle = 1,
};

/// \brief State of one input point after (or during) a run; the GP3 states, plus FIXED.
enum class PointState : std::uint8_t {
  None = 0,     ///< not part of the input: outside the indices, non-finite, or a duplicate
  Free = 1,     ///< usable but not used by any triangle
  Front = 2,    ///< on an active edge (only seen in cancelled runs and while growing)
  Boundary = 3, ///< on a boundary loop of the finished mesh
  Fixed = 4,    ///< interior: its fan of triangles is closed
};

/// \brief When an organized cloud (an image: width x height, row-major) is meshed on its pixel
/// grid instead of by region growing (docs/algorithm.md §10).
enum class GridMode : std::uint8_t {
  /// On the grid when the cloud is organized and lies on it (each point where its pixel's ray
  /// puts it); else by growth, with a warning saying why.
  Auto = 0,
  /// On the grid or not at all: an organized cloud that does not lie on its grid is an error.
  Always = 1,
  /// Always by region growing, as an unorganized cloud.
  Never = 2,
};

/// pi, for defaults in radians: the POSIX macro for it is not standard C++ (MSVC hides it).
constexpr double kPi = 3.141592653589793238462643383279502884;

/// \brief Largest coordinate magnitude the engine works with: squared distances between points
/// this far out still fit in a double. Points beyond it are skipped like non-finite ones.
constexpr double kMaxCoordinate = 1e150;

/// \brief Whether the engine can use a point at all: finite, and within kMaxCoordinate.
inline bool usablePosition(const Eigen::Vector3d& p) {
  return (p.array().abs() <= kMaxCoordinate).all(); // false for NaN too
}

/// \brief Largest k_nearest accepted: the paper works with 20..50, and the growth's cost rises
/// with k times the list length, so thousands would only make a run take minutes.
constexpr int kMaxKNearest = 500;
/// \brief Largest max_hole_edges accepted: a hole is closed by a search cubic in its edges.
constexpr int kMaxHoleEdges = 100;
/// \brief Smallest Parameters::block_points accepted (other than 0): smaller blocks would be
/// mostly seam.
constexpr int kMinBlockPoints = 1000;
/// \brief Largest retry_passes accepted (each pass stops early once nothing changes).
constexpr int kMaxRetryPasses = 100;

/// \brief Every tunable of the algorithm, with the paper's defaults. validateParameters()
/// accepts any value of every field, reporting those out of range.
struct Parameters {
  /// k of the k-nearest-neighbour lists (paper: 20..50, 30 in all its experiments), in
  /// [3, kMaxKNearest].
  int k_nearest = 30;
  /// Opening angle theta of faces F2/F3, radians, in [0, pi/2) (paper: 45 degrees).
  double theta = kPi / 4.0;
  /// Candidate ranking.
  EnergyMode energy = EnergyMode::Literal;
  /// No triangle with a smaller angle is ever made (degeneracy guard), radians. Random and
  /// scanned samples hold pairs of points far closer than the spacing (on a uniform random
  /// sample, about one point in a thousand lies within 0.05 spacings of another), and a point
  /// that close to another can only be meshed with angles of that order: a larger guard leaves
  /// a crack there. CGAL's advancing front makes angles down to the same order on such samples.
  double min_triangle_angle = 0.1 * kPi / 180.0;
  /// Largest angle between the normals of a new triangle and each mesh triangle it shares an
  /// edge with, radians, in (0, pi). pi/2 is the paper's face F1 (candidates strictly in front
  /// of the edge); a little more lets the front cross 90-degree creases (CAD parts, boxes).
  double max_normal_deviation = 100.0 * kPi / 180.0;
  /// Candidates that turn the surface by more than this (radians) are tried only after every
  /// smoother one has failed: E' alone would happily fold the front under a sharp corner.
  double preferred_max_fold = 60.0 * kPi / 180.0;
  /// Largest angle between a new triangle's normal and the (unoriented) plane fitted to the
  /// k nearest neighbours of each of its vertices, radians; only where that fit is planar.
  /// Stops the surface from folding over itself where scans overlap or noise is high.
  double max_surface_deviation = 60.0 * kPi / 180.0;
  /// How often boundary edges are tried again after the mesh around them has grown, in
  /// [0, kMaxRetryPasses].
  int retry_passes = 2;
  /// Boundary loops with at most this many edges are closed, in [0, kMaxHoleEdges] (below 3:
  /// none).
  int max_hole_edges = 8;
  /// A triangle joining two front loops of one component adds a handle. Such triangles wait
  /// until growth has stopped everywhere else and small holes are closed, and are then made
  /// only where both loops have at least this many edges: what a real tunnel leaves are two
  /// loops round its cross-section (6 and 9 edges at the thinnest handle of the 4,500-point
  /// fertility model), while a shorter loop is a hole.
  int min_tunnel_edges = 6;
  /// The seed triangle of a component is oriented so that its normal agrees with this axis.
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  /// When normals are supplied, use them to orient seed triangles.
  bool use_input_normals = true;
  /// The points are one scan, seen from `viewpoint` (in their frame): seeds face it, none is
  /// taken edge-on to it, no triangle is a back face to it, and each component is turned to
  /// face it (docs/algorithm.md §4 rule 10, §6). Off by default: a cloud merged from several
  /// views has no one viewpoint (see EngineInput::viewpoints). Organized clouds on their grid
  /// always face their sensor; this is for unorganized scans.
  bool use_viewpoint = false;
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  /// A seed that neither input normals, nor the mesh near it, nor `up` orients faces away from
  /// this point (in the points' frame) instead of the points' centroid. Pieces of one cloud
  /// meshed apart (pcl_ipd.distributed's slabs) give it the whole cloud's centroid, so that
  /// their seeds follow one rule.
  bool use_outward_centre = false;
  Eigen::Vector3d outward_centre = Eigen::Vector3d::Zero();
  /// Clouds of at least 1.5 times this many usable points are cut into blocks of about this many
  /// (along the points' Morton order), grown on their own in parallel (OpenMP threads) and
  /// joined by growth resumed from their meshes (docs/algorithm.md §8). The blocks depend on
  /// the points and this number alone, so the mesh is the same whatever the thread count. 0
  /// grows the whole cloud as one block; else at least kMinBlockPoints.
  int block_points = 250000;

  /// Organized clouds: on the pixel grid or by growth (see GridMode).
  GridMode grid_mode = GridMode::Auto;
  /// On the grid, an edge closer than this to the sensor's ray through it, radians in
  /// [0, pi/2), runs along a depth discontinuity (from a foreground object to what lies behind
  /// it) when it is also longer than max_depth_jump: no triangle has such an edge. This is
  /// OrganizedFastMesh's angle tolerance, default 12.5 degrees as there.
  double min_view_angle = 12.5 * kPi / 180.0;
  /// Depth steps along the ray up to this fraction of the range are the surface, not a
  /// discontinuity: noise and depth quantisation of RGB-D sensors grow with range (a Kinect's
  /// steps are about 1 % of the range at 3 m). Scale-free; in [0, 1].
  double max_depth_jump = 0.08;
  /// On the grid, no triangle has an edge longer than a + b r + c r^2, r the range of its nearer
  /// end (OrganizedFastMesh::setMaxEdgeLength); all three 0 (the default): no such limit.
  std::array<double, 3> max_edge_length = {0.0, 0.0, 0.0};
};

/// \brief What a progress callback is told.
struct Progress {
  const char* stage = ""; ///< "neighbours", "preparation", "growth", "holes"
  std::size_t done = 0;   ///< points used (growth), points processed (neighbours), pixels (grid)
  std::size_t total = 0;  ///< usable points (pixels on the grid)
  std::size_t triangles = 0;
};

/// \brief Return false to cancel the run; the result then holds a consistent partial mesh.
/// Always called on the thread that started the run.
using ProgressCallback = std::function<bool(const Progress&)>;

/// \brief Receives growth events, for viewers and debugging. All indices are engine-local.
class GrowthObserver {
public:
  virtual ~GrowthObserver() = default;
  /// A new component starts with this seed triangle (already oriented); sent right after the
  /// triangle() event that added it.
  virtual void seed(int /*component*/, const std::array<int, 3>& /*triangle*/) {}
  /// A triangle was added while processing active edge from -> to; seed triangles and closed
  /// holes are reported too (a seed with from = to = -1); with removed() they replay the mesh.
  virtual void triangle(const std::array<int, 3>& /*triangle*/, int /*from*/, int /*to*/) {}
  /// Active edge from -> to was processed: `ranked` holds its candidates (points inside its
  /// influence region, best energy first) and `chosen` the one taken, or -1. Called once the
  /// outcome is known: after the triangle() events it produced, before boundary() when nothing
  /// fitted.
  virtual void edge(int /*from*/, int /*to*/, const std::vector<int>& /*ranked*/, int /*chosen*/) {}
  /// A triangle was taken out again: small holes that cannot be closed are retracted and grown
  /// anew. triangle() minus removed() events replay the final mesh.
  virtual void removed(const std::array<int, 3>& /*triangle*/) {}
  /// The directed front edge from -> to found no candidate and became a boundary edge.
  virtual void boundary(int /*from*/, int /*to*/) {}
  /// The component finished growing.
  virtual void componentDone(int /*component*/) {}
};

/// \brief Wall time per stage, seconds.
struct StageTimes {
  double neighbours = 0;  ///< kNN queries (filled by the caller that runs them)
  double preparation = 0; ///< cleaning lists, duplicates, spacing, normalisation
  double growth = 0;      ///< also the grid's triangles, on an organized cloud
  double holes = 0;
  double output = 0; ///< loops, states, conversion back (partly filled by the caller)
};

/// \brief Everything a run produces. Vertex indices refer to the engine's input arrays.
struct Result {
  std::vector<std::array<int, 3>> triangles;    ///< counter-clockwise about the outward normal
  std::vector<PointState> states;               ///< one per input point
  std::vector<int> part_ids;                    ///< component per input point, -1 when unused
  std::vector<std::vector<int>> boundary_loops; ///< each loop ordered along the front direction
  int components = 0;
  int blocks = 1; ///< blocks the cloud was cut into and grown on their own (block_points)
  /// How the mesh was made: "growth" (region growing on kNN lists) or "grid" (an organized
  /// cloud on its pixel grid).
  std::string method = "growth";
  /// Grid only: the camera model the pixels were found to follow, "pinhole" or "spherical".
  std::string projection;
  /// Grid only: usable points left unused because they lie too far from their pixel's ray for
  /// the grid to be a valid chart of the surface there.
  std::size_t off_grid = 0;
  std::size_t duplicates = 0;   ///< points dropped as exact or near duplicates
  std::size_t holes_filled = 0; ///< loops closed by ear clipping
  double mean_spacing = 0;      ///< median nearest-neighbour distance, input units
  bool cancelled = false;
  bool ok = false;                   ///< false when the input could not be triangulated at all
  std::string message;               ///< why nothing (or only part) was produced, if so
  std::vector<std::string> warnings; ///< things the caller should tell the user
  StageTimes times;
};

} // namespace pcl_ipd
