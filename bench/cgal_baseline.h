#pragma once
/// \file cgal_baseline.h
/// \brief CGAL's advancing front surface reconstruction as a CGAL user runs it, for side-by-side
/// timings. Only built when CGAL is found (PCL_IPD_BENCH_HAVE_CGAL, see cgal_baseline.cmake):
/// CGAL is GPL, so it stays a benchmark-only dependency and never reaches the library.

#include <Eigen/Core>

#include <array>
#include <vector>

namespace pcl_ipd_bench {

struct CgalRun {
  std::vector<std::array<int, 3>> triangles; ///< indices into the input points, CGAL's orientation
  double delaunay_seconds = 0;
  double mesh_seconds = 0;
};

/// CGAL's advancing_front_surface_reconstruction as a CGAL user runs it (default parameters,
/// radius_ratio_bound 5, beta 0.52, default priority): a 3D Delaunay triangulation over the
/// Exact_predicates_inexact_constructions_kernel, then the reconstruction on it; the two stages
/// are timed separately (wall clock). The facets keep the vertex order CGAL reports them in.
/// Fewer than 4 usable points, or all of them collinear, give no triangles; a coplanar input is
/// meshed the way CGAL does it (lifted by an extra vertex that never appears in the output).
/// Non-finite points are left out; duplicates share one vertex.
CgalRun runCgalAdvancingFront(const std::vector<Eigen::Vector3d>& points);

/// CGAL's scale-space reconstruction (Digne et al. 2011) as its manual shows it: the points are
/// smoothed by 4 iterations of the Weighted_PCA_smoother (default 12 neighbours, 300 samples),
/// the smoothed copy is meshed by the Advancing_front_mesher (default bounds), and the facets are
/// written as indices of the raw points. delaunay_seconds holds the smoothing, mesh_seconds the
/// meshing. Fewer than 4 finite points give no triangles.
CgalRun runCgalScaleSpace(const std::vector<Eigen::Vector3d>& points);

} // namespace pcl_ipd_bench
