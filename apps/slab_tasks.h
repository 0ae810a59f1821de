#pragma once
/// \file slab_tasks.h
/// \brief Meshing a cloud file in slabs that do not wait for one another, for a cluster
/// (pcl_ipd.distributed runs these as Dask tasks; docs/algorithm.md §12). Every slab is meshed
/// on its own, with an overlap, and keeps what lies away from its cuts; each seam between two
/// slabs is then meshed on its own too, resumed from the rims the two slabs left it. No task
/// needs more than its slab or its seam in memory, the seams need only the slabs beside them,
/// and what each task makes depends on the plan alone: the mesh is the same whatever runs the
/// tasks, in whatever order.

#include "tile_support.h"

#include <pcl_ipd/engine/triangulate.h>

#include <atomic>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace pcl_ipd_cli {

/// \brief A cut between two slabs and the band about it that the seam task meshes.
struct Seam {
  double cut = 0;
  double spacing = 0; ///< median neighbour distance about the cut
  double halfWidth() const;
  double before() const { return cut - halfWidth(); } ///< where the band begins
  double after() const { return cut + halfWidth(); }  ///< and ends
  /// The one test of a point being in the band, for the slabs' rims and the seam's points.
  bool inBand(double x) const;
};

/// \brief How a cloud is cut into slabs across its longest axis: data alone decides it.
struct SlabPlan {
  std::vector<std::string> paths; ///< the files, their points numbered through in this order
  int axis = 0;
  std::vector<Seam> seams;                ///< seams[j] lies between slab j and slab j + 1
  std::vector<std::uint64_t> slab_points; ///< usable points in each slab
  std::vector<std::uint64_t> slab_loaded; ///< points each slab task loads (its overlaps too)
  std::vector<std::pair<double, double>> chunk_range; ///< CloudProfile::chunk_range
  std::uint64_t points = 0, usable = 0;
  /// The usable points' centroid: every task orients the seeds nothing else orients away from
  /// it (Parameters::outward_centre), so that they follow one rule.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  std::vector<std::string> warnings;

  int slabs() const { return static_cast<int>(seams.size()) + 1; }
  /// The range of the axis slab s holds, [lo, hi): from cut to cut.
  std::pair<double, double> slabRange(int s) const;
};

/// \brief Two passes over the files (and one more for the spacing about each cut) to cut them
/// into slabs of about `slab_points` usable points each. Slabs too thin for the bands about
/// their two cuts are merged with the next. Returns "" or the error.
std::string planSlabs(const std::vector<std::string>& paths, std::uint64_t slab_points,
                      SlabPlan& plan, const std::atomic<bool>* cancel = nullptr);

/// \brief Triangles one task hands the seam task beside it, in point ids: they lie across the
/// band's edge; the finished ones, outside the band, get no new triangle.
struct Rim {
  std::vector<Tri> triangles;
  std::vector<std::uint32_t> finished;
};

struct SlabMesh {
  std::vector<Tri> written; ///< the slab's part of the final mesh, in point ids
  Rim before, after;        ///< for the seams before and after it
  std::uint64_t loaded = 0; ///< points it held
  double seconds = 0;
  std::vector<std::string> warnings;
  bool cancelled = false;
};

/// \brief Meshes slab s of the plan. Returns "" or the error.
std::string meshSlab(const SlabPlan& plan, int s, const pcl_ipd::Parameters& params,
                     const pcl_ipd::EngineCallbacks& callbacks, SlabMesh& out);

struct SeamMesh {
  std::vector<Tri> triangles; ///< the seam's part of the final mesh, both rims among them
  std::uint64_t loaded = 0;
  double seconds = 0;
  std::vector<std::string> warnings;
  bool cancelled = false;
};

/// \brief Meshes seam j of the plan, resumed from slab j's `after` rim (`left`) and slab j + 1's
/// `before` rim (`right`). Returns "" or the error.
std::string stitchSeam(const SlabPlan& plan, int j, const Rim& left, const Rim& right,
                       const pcl_ipd::Parameters& params, const pcl_ipd::EngineCallbacks& callbacks,
                       SeamMesh& out);

} // namespace pcl_ipd_cli
