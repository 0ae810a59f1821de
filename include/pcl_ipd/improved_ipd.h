#pragma once
/// \file improved_ipd.h
/// \brief pcl::ImprovedIPD: improved intrinsic-property-driven triangulation (Long, Zhao et al.,
/// MINES 2009) of unorganized points, as a pcl::MeshConstruction.

#include <pcl_ipd/engine/types.h>

#include <pcl/PolygonMesh.h>
#include <pcl/surface/reconstruction.h>
#include <pcl/Vertices.h>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace pcl {

/** \brief Region-growing triangulation that interpolates the input points.
 *
 * Needs no normals: from a seed triangle at the topmost point it grows a consistently oriented,
 * edge- and vertex-manifold mesh, picking for every active edge the candidate of its open
 * influence region (faces F1, F2, F3, angle theta) with the lowest energy E' that keeps the mesh
 * free of self-intersections. Further connected components are seeded in turn.
 *
 * Polygon indices always refer to the input cloud (also when setIndices() selects a subset), so
 * they index output.cloud of reconstruct(pcl::PolygonMesh&). Per-point outputs are sized like
 * the input cloud.
 */
template <typename PointInT> class ImprovedIPD : public MeshConstruction<PointInT> {
public:
  using Ptr = shared_ptr<ImprovedIPD<PointInT>>;
  using ConstPtr = shared_ptr<const ImprovedIPD<PointInT>>;

  using MeshConstruction<PointInT>::tree_;
  using MeshConstruction<PointInT>::input_;
  using MeshConstruction<PointInT>::indices_;
  using MeshConstruction<PointInT>::initCompute;
  using MeshConstruction<PointInT>::deinitCompute;

  using PointCloudIn = pcl::PointCloud<PointInT>;
  using PointCloudInConstPtr = typename PointCloudIn::ConstPtr;

  /** \brief The engine's types under this class, so that callers need one namespace. */
  using PointState = pcl_ipd::PointState;
  using EnergyMode = pcl_ipd::EnergyMode;
  using Parameters = pcl_ipd::Parameters;
  using Progress = pcl_ipd::Progress;
  using GrowthObserver = pcl_ipd::GrowthObserver;
  using GridMode = pcl_ipd::GridMode;

  /** \brief The numbers getPointStates() uses: pcl::GreedyProjectionTriangulation's GP3Type,
   * so that code written for GP3 reads them right. FRINGE is a point on an active edge (only in
   * a cancelled run), COMPLETED one whose fan is closed. */
  enum GP3Type { NONE = -1, FREE = 0, FRINGE = 1, BOUNDARY = 2, COMPLETED = 3 };

  ImprovedIPD() = default;

  /** \brief Number of nearest neighbours searched per point (paper: 20..50; default 30). */
  void setKNearest(int k) { params_.k_nearest = k; }
  int getKNearest() const { return params_.k_nearest; }

  /** \brief Opening angle theta of faces F2/F3 in radians, in [0, pi/2) (default pi/4). */
  void setTheta(double theta) { params_.theta = theta; }
  double getTheta() const { return params_.theta; }

  /** \brief Candidate ranking: the paper's eq. (8) (default) or its half-angle variant. */
  void setEnergyMode(pcl_ipd::EnergyMode mode) { params_.energy = mode; }
  pcl_ipd::EnergyMode getEnergyMode() const { return params_.energy; }

  /** \brief Triangles with a smaller angle are never made, radians (default 0.1 degree). */
  void setMinimumTriangleAngle(double angle) { params_.min_triangle_angle = angle; }
  double getMinimumTriangleAngle() const { return params_.min_triangle_angle; }

  /** \brief Largest angle between a new triangle's normal and its neighbours', radians, in
   * (0, pi) (default 100 degrees; pi/2 is the paper's face F1). */
  void setMaximumNormalDeviation(double angle) { params_.max_normal_deviation = angle; }
  double getMaximumNormalDeviation() const { return params_.max_normal_deviation; }

  /** \brief Candidates turning the surface by more than this (radians) are tried only after
   * every smoother one failed (default 60 degrees). */
  void setPreferredMaximumFold(double angle) { params_.preferred_max_fold = angle; }
  double getPreferredMaximumFold() const { return params_.preferred_max_fold; }

  /** \brief Largest angle between a triangle and the plane fitted to its vertices' neighbours,
   * radians, in (0, pi/2]; pi/2 switches the test off (default 60 degrees). */
  void setMaximumSurfaceDeviation(double angle) { params_.max_surface_deviation = angle; }
  double getMaximumSurfaceDeviation() const { return params_.max_surface_deviation; }

  /** \brief How often boundary edges are retried once the mesh has grown (default 2). */
  void setRetryPasses(int passes) { params_.retry_passes = passes; }
  int getRetryPasses() const { return params_.retry_passes; }

  /** \brief Boundary loops of at most this many edges are closed (default 8; 0 keeps all). */
  void setMaximumHoleEdges(int edges) { params_.max_hole_edges = edges; }
  int getMaximumHoleEdges() const { return params_.max_hole_edges; }

  /** \brief Handles (a triangle joining two front loops of one component) are made only after
   * growth has stopped and small holes are closed, between loops of at least this many edges
   * that both run round a tunnel (default 6; docs/algorithm.md §5). */
  void setMinimumTunnelEdges(int edges) { params_.min_tunnel_edges = edges; }
  int getMinimumTunnelEdges() const { return params_.min_tunnel_edges; }

  /** \brief Axis that the seed triangle of each component faces (default +z, as the paper). */
  void setUpAxis(const Eigen::Vector3d& up) { params_.up = up; }
  Eigen::Vector3d getUpAxis() const { return params_.up; }

  /** \brief Orient seed triangles by the input normals when PointInT has them (default on). */
  void setUseInputNormals(bool use) { params_.use_input_normals = use; }
  bool getUseInputNormals() const { return params_.use_input_normals; }

  /** \brief Clouds of at least 1.5 times this many points are grown in blocks of about this many,
   * in parallel on OpenMP's threads, and joined (default 250000; 0: one block; else at least
   * pcl_ipd::kMinBlockPoints). The mesh does not depend on the thread count. */
  void setBlockPoints(int points) { params_.block_points = points; }
  int getBlockPoints() const { return params_.block_points; }

  /** \brief Organized clouds (height > 1: RGB-D and stereo frames, range images) are meshed on
   * their pixel grid, in milliseconds, when their points lie where their pixels' rays from the
   * sensor pose (sensor_origin_, sensor_orientation_) put them; else grown, with a warning
   * (GridMode::Auto, the default). GridMode::Always makes that an error, GridMode::Never always
   * grows. See pcl_ipd::triangulateGrid() and docs/algorithm.md §10. */
  void setGridMode(pcl_ipd::GridMode mode) { params_.grid_mode = mode; }
  pcl_ipd::GridMode getGridMode() const { return params_.grid_mode; }

  /** \brief On the grid, no triangle edge makes a smaller angle with the sensor's ray, radians
   * in [0, pi/2) (default 12.5 degrees): the depth-discontinuity test, as
   * OrganizedFastMesh::setAngleTolerance(). */
  void setMinimumViewAngle(double angle) { params_.min_view_angle = angle; }
  double getMinimumViewAngle() const { return params_.min_view_angle; }

  /** \brief On the grid, no triangle edge is longer than a + b r + c r^2, r the range of its
   * nearer end, as OrganizedFastMesh::setMaxEdgeLength(); all 0 (default): no limit. */
  void setMaxEdgeLength(double a, double b = 0, double c = 0) {
    params_.max_edge_length = {a, b, c};
  }

  /** \brief The points are one scan seen from `viewpoint`: seeds face it and no triangle is a
   * back face to it (pcl_ipd::Parameters::use_viewpoint). Not for clouds merged from several
   * views (see setPointViewpoints()). */
  void setViewpoint(const Eigen::Vector3d& viewpoint) {
    params_.use_viewpoint = true;
    params_.viewpoint = viewpoint;
  }
  /** \brief As setViewpoint(), from the input cloud's sensor_origin_ at each reconstruct(). */
  void setUseSensorOrigin(bool use) { use_sensor_origin_ = use; }
  bool getUseSensorOrigin() const { return use_sensor_origin_; }
  /** \brief No viewpoint (the default): an unorganized cloud may come from many views. Per-point
   * viewpoints (setPointViewpoints(), the point type's fields) are still used. */
  void unsetViewpoint() {
    params_.use_viewpoint = false;
    use_sensor_origin_ = false;
  }

  /** \brief Where the sensor that saw each point stood, one entry per point of the input cloud
   * (in its frame), for a cloud merged from scans taken from several places: the mesh faces
   * the sensors of its points as setViewpoint() faces one (docs/algorithm.md §6). An entry with
   * a non-finite coordinate gives no vote; a setViewpoint() or setUseSensorOrigin() viewpoint,
   * if set, votes for it instead. Takes precedence over the point type's vp_x, vp_y, vp_z. A
   * size other than the cloud's is an error at reconstruct(). nullptr (the default): none. */
  using Viewpoints = std::vector<Eigen::Vector3d>;
  using ViewpointsConstPtr = std::shared_ptr<const Viewpoints>;
  void setPointViewpoints(const ViewpointsConstPtr& viewpoints) { point_viewpoints_ = viewpoints; }
  ViewpointsConstPtr getPointViewpoints() const { return point_viewpoints_; }
  /** \brief Whether a point type with viewpoint fields (pcl::PointWithViewpoint's vp_x, vp_y,
   * vp_z) gives each point's viewpoint as setPointViewpoints() does (default true). Fields left
   * at PCL's default, 0, put every point's sensor at the origin. */
  void setUseViewpointFields(bool use) { use_viewpoint_fields_ = use; }
  bool getUseViewpointFields() const { return use_viewpoint_fields_; }

  /** \brief All parameters at once. */
  void setParameters(const pcl_ipd::Parameters& params) { params_ = params; }
  const pcl_ipd::Parameters& getParameters() const { return params_; }

  /** \brief Called during the run, always on the thread that called reconstruct(); return
   * false from it to cancel (a consistent partial mesh results). */
  void setProgressCallback(pcl_ipd::ProgressCallback callback) { progress_ = std::move(callback); }

  /** \brief Resume growth from these triangles instead of starting afresh: each indexes three
   * points of the input cloud (within setIndices(), if given), counter-clockwise about the
   * outward normal. Growth continues from their boundary edges into the points they do not use
   * and seeds new components where it cannot reach; the triangles stay as they are and come
   * first in the output, in this order. They must form an oriented edge- and vertex-manifold
   * mesh without degenerate (see setMinimumTriangleAngle()) or intersecting triangles, else
   * reconstruct() fails with an error. To add a scan to a finished mesh, append its points to
   * the cloud and pass the mesh here (docs/algorithm.md §7). An empty vector starts afresh.
   * \param[in] trusted the polygons are an earlier result of this class on these points: their
   * test against each other, most of the cost of resuming a large mesh, is skipped (and without
   * a search method set, only the part of the mesh that growth can change is loaded; see
   * pcl_ipd::resumeFromMesh()). */
  void setInitialPolygons(const std::vector<pcl::Vertices>& polygons, bool trusted = false) {
    initial_polygons_ = polygons;
    initial_trusted_ = trusted;
  }
  const std::vector<pcl::Vertices>& getInitialPolygons() const { return initial_polygons_; }

  /** \brief Receives every growth event, with indices into the input cloud; this class keeps
   * it alive as long as it holds it. Null for none. */
  void setGrowthObserver(std::shared_ptr<pcl_ipd::GrowthObserver> observer) {
    observer_ = std::move(observer);
  }
  void setGrowthObserver(std::nullptr_t) { observer_.reset(); }
  /** \brief As above, with an observer the caller keeps alive until the last reconstruct(). */
  [[deprecated("pass a std::shared_ptr: the raw pointer must outlive every reconstruct()")]] void
  setGrowthObserver(pcl_ipd::GrowthObserver* observer) {
    observer_ = std::shared_ptr<pcl_ipd::GrowthObserver>(std::shared_ptr<void>(), observer);
  }

  void reconstruct(pcl::PolygonMesh& output) override;
  void reconstruct(std::vector<pcl::Vertices>& polygons) override;

  /** \brief Per input point: its state in GP3's numbers (GP3Type), as
   * GreedyProjectionTriangulation::getPointStates() gives them. */
  std::vector<int> getPointStates() const {
    std::vector<int> gp3(point_states_.size());
    for (std::size_t p = 0; p < gp3.size(); ++p) gp3[p] = toGP3Type(point_states_[p]);
    return gp3;
  }
  /** \brief Per input point: its state, typed. */
  const std::vector<pcl_ipd::PointState>& getPointStateValues() const { return point_states_; }
  /** \brief The GP3Type number of a state. */
  static int toGP3Type(pcl_ipd::PointState state) {
    switch (state) {
    case pcl_ipd::PointState::Free:
      return FREE;
    case pcl_ipd::PointState::Front:
      return FRINGE;
    case pcl_ipd::PointState::Boundary:
      return BOUNDARY;
    case pcl_ipd::PointState::Fixed:
      return COMPLETED;
    default:
      return NONE;
    }
  }
  /** \brief Per input point: its connected component, or -1 when no triangle uses it. */
  std::vector<int> getPartIDs() const { return part_ids_; }
  /** \brief Boundary loops of the last mesh as ordered input-cloud indices. */
  std::vector<pcl::Indices> getBoundaryLoops() const { return boundary_loops_; }
  /** \brief Number of connected components of the last mesh. */
  int getNumberOfComponents() const { return summary_.components; }
  /** \brief True when the last run was cancelled through the progress callback. */
  bool wasCancelled() const { return summary_.cancelled; }
  /** \brief Counts, timings and messages of the last run (triangles are not kept here). */
  const pcl_ipd::Result& getRunSummary() const { return summary_; }

protected:
  void performReconstruction(pcl::PolygonMesh& output) override;
  void performReconstruction(std::vector<pcl::Vertices>& polygons) override;
  std::string getClassName() const override { return "ImprovedIPD"; }

private:
  /** \brief Shared body of both reconstruct() overloads; false when nothing could be done. */
  bool prepare();
  void run(std::vector<pcl::Vertices>& polygons);
  /** \brief An organized cloud on its pixel grid; false (nothing done) when it is to be grown
   * instead. */
  bool runOnGrid(std::vector<pcl::Vertices>& polygons);
  /** \brief A run's result into the PCL outputs; `to_cloud` maps its indices to the cloud's
   * (null: they are the cloud's). */
  void publish(pcl_ipd::Result result, const pcl::Indices* to_cloud,
               std::vector<pcl::Vertices>& polygons);
  void clearOutputs();

  pcl_ipd::Parameters params_;
  pcl_ipd::ProgressCallback progress_;
  std::shared_ptr<pcl_ipd::GrowthObserver> observer_;
  std::vector<pcl::Vertices> initial_polygons_;
  bool initial_trusted_ = false;
  bool use_sensor_origin_ = false;
  ViewpointsConstPtr point_viewpoints_;
  bool use_viewpoint_fields_ = true;
  bool init_failed_ = false; ///< the last run's initCompute() failed

  pcl::Indices usable_; ///< cloud indices of the finite points among indices_
  std::vector<pcl_ipd::PointState> point_states_;
  std::vector<int> part_ids_;
  std::vector<pcl::Indices> boundary_loops_;
  pcl_ipd::Result summary_;
};

} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl_ipd/impl/improved_ipd.hpp>
#endif
