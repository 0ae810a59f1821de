#pragma once
/// \file bench_quality.h
/// \brief Quality of one output mesh, by the project's own checker (test/support/mesh_checker.h)
/// and against the input's ground truth.

#include <array>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace pcl_ipd_bench {

struct Input;

/// Trivially copyable: the child process that ran the method sends it back through a pipe.
struct Quality {
  bool full = false; ///< false: only triangles and hash were computed (a repetition's check)
  std::uint64_t triangles = 0;
  std::uint64_t vertices_used = 0;
  std::uint64_t components = 0;
  std::uint64_t boundary_loops = 0;
  std::uint64_t boundary_edges = 0;
  std::uint64_t non_manifold_edges = 0;
  std::uint64_t non_manifold_vertices = 0;
  std::uint64_t inconsistent_edges = 0;
  std::uint64_t self_intersecting_pairs = 0;
  std::uint64_t degenerate_triangles = 0;
  std::uint64_t duplicate_triangles = 0;
  std::uint64_t out_of_range_indices = 0;
  std::int64_t euler_characteristic = 0;
  /// Handles summed over components, (2 components - euler - loops) / 2.
  double genus() const {
    return (2.0 * static_cast<double>(components) - static_cast<double>(euler_characteristic) -
            static_cast<double>(boundary_loops)) /
           2.0;
  }
  double min_angle_deg = 0;
  double share_below_10deg = 0;
  bool clean_manifold = false; ///< MeshReport::isCleanManifold(): no defect of any kind above
  bool has_outward = false;    ///< the input knows its outward normals
  double outward_fraction = 0;
  bool has_sensor = false;       ///< the input is a scan from a known sensor (Input::scan)
  double back_face_fraction = 0; ///< triangles facing away from it beyond a cosine of -0.3
  /// Of the triangles facing it or away beyond a cosine of 0.3, those facing against most of
  /// their component's: folds, whichever way the method oriented the component.
  double folded_fraction = 0;
  bool has_distance = false;  ///< the input has a ground truth
  double distance_mean = 0;   ///< area-weighted, in mean spacings of the input
  double distance_max = 0;    ///< in mean spacings of the input
  std::uint64_t hash = 0;     ///< of the triangle list in order, for the determinism check
  std::uint64_t set_hash = 0; ///< of the oriented triangles regardless of order and rotation
  double check_seconds = 0;   ///< how long these checks took (not part of any method's time)
};
static_assert(std::is_trivially_copyable<Quality>::value, "Quality goes through a pipe");

/// Barycentric sample points per triangle for the distance: the centroid and the edge midpoints.
constexpr int kDistanceSamplesPerTriangle = 4;

/// Everything above for triangles (indices into input.points), with the self-intersection test
/// on; with full = false only what the determinism check needs (triangles, hash).
Quality measureQuality(const Input& input, const std::vector<std::array<int, 3>>& triangles,
                       bool full);

} // namespace pcl_ipd_bench
