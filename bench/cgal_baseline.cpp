#include "cgal_baseline.h"

#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Scale_space_reconstruction_3/Advancing_front_mesher.h>
#include <CGAL/Scale_space_reconstruction_3/Weighted_PCA_smoother.h>
#include <CGAL/Scale_space_surface_reconstruction_3.h>
#include <CGAL/Triangulation_data_structure_3.h>

#include <chrono>
#include <cstddef>
#include <utility>

namespace pcl_ipd_bench {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
// The reconstruction's own vertex base already carries a std::size_t info(), which the
// Delaunay range constructor fills from (point, index) pairs: that is how the facets get back
// to input indices without a second lookup structure.
using Tds = CGAL::Triangulation_data_structure_3<
    CGAL::Advancing_front_surface_reconstruction_vertex_base_3<Kernel>,
    CGAL::Advancing_front_surface_reconstruction_cell_base_3<Kernel>>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;
using Reconstruction = CGAL::Advancing_front_surface_reconstruction<Delaunay>;

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace

CgalRun runCgalAdvancingFront(const std::vector<Eigen::Vector3d>& points) {
  CgalRun run;

  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::pair<Kernel::Point_3, std::size_t>> indexed;
  indexed.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    // A NaN coordinate would break the triangulation's predicates; a CGAL user filters them first.
    if (points[i].allFinite())
      indexed.emplace_back(Kernel::Point_3(points[i].x(), points[i].y(), points[i].z()), i);
  if (indexed.size() < 4) return run;
  // The range constructor sorts the points spatially first, which inserting one by one would not.
  Delaunay dt(indexed.begin(), indexed.end());
  run.delaunay_seconds = since(t0);
  // A flat input (dimension 2) is left to CGAL, which lifts it with one extra vertex of its own
  // and meshes the plane, as it would for any user; only collinear or coincident points, where
  // its run() stops at once, give nothing.
  if (dt.dimension() < 2) return run;

  t0 = std::chrono::steady_clock::now();
  Reconstruction reconstruction(dt);
  reconstruction.run(5.0, 0.52);
  // The 2D surface structure also holds faces that only close off boundaries; those are skipped,
  // and each kept face is written in its own vertex order, as CGAL's index output does.
  const auto& surface = reconstruction.triangulation_data_structure_2();
  for (auto face = surface.faces_begin(); face != surface.faces_end(); ++face) {
    if (!face->is_on_surface()) continue;
    run.triangles.push_back({static_cast<int>(face->vertex(0)->vertex_3()->info()),
                             static_cast<int>(face->vertex(1)->vertex_3()->info()),
                             static_cast<int>(face->vertex(2)->vertex_3()->info())});
  }
  run.mesh_seconds = since(t0);
  return run;
}

CgalRun runCgalScaleSpace(const std::vector<Eigen::Vector3d>& points) {
  using ScaleSpace = CGAL::Scale_space_surface_reconstruction_3<Kernel>;
  using Smoother = CGAL::Scale_space_reconstruction_3::Weighted_PCA_smoother<Kernel>;
  using Mesher = CGAL::Scale_space_reconstruction_3::Advancing_front_mesher<Kernel>;
  CgalRun run;
  std::vector<Kernel::Point_3> finite;
  std::vector<int> index; // finite point -> input index
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite()) {
      finite.emplace_back(points[i].x(), points[i].y(), points[i].z());
      index.push_back(static_cast<int>(i));
    }
  if (finite.size() < 4) return run;
  auto t0 = std::chrono::steady_clock::now();
  ScaleSpace reconstruction(finite.begin(), finite.end());
  reconstruction.increase_scale(4, Smoother());
  run.delaunay_seconds = since(t0);
  t0 = std::chrono::steady_clock::now();
  reconstruction.reconstruct_surface(Mesher());
  for (auto f = reconstruction.facets_begin(); f != reconstruction.facets_end(); ++f)
    run.triangles.push_back({index[(*f)[0]], index[(*f)[1]], index[(*f)[2]]});
  run.mesh_seconds = since(t0);
  return run;
}

} // namespace pcl_ipd_bench
