#pragma once
/// \file triangulate.h
/// \brief The improved IPD engine: plain arrays in, triangles out. Compiled once, no PCL.

#include <pcl_ipd/engine/types.h>

#include <vector>

namespace pcl_ipd {

/// \brief The engine's input: positions, their neighbour lists, optional normals.
///
/// neighbours holds, for point p, the entries [p*stride, (p+1)*stride): indices of other points,
/// nearest first; -1 pads short lists, and p itself, out-of-range and repeated entries are
/// ignored. Lists may be longer than Parameters::k_nearest (the k nearest are used).
/// triangulate() takes the input by value and frees it once it has its working copy, so moving
/// the vectors in keeps the peak memory of large clouds down.
struct EngineInput {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> neighbours;
  int stride = 0;
  /// Optional: empty, or one per point; non-finite or zero entries are ignored.
  std::vector<Eigen::Vector3d> normals;
  /// Optional: triangles already made on some of the points, each counter-clockwise about its
  /// outward normal, to resume growth from (docs/algorithm.md §7). They must form an oriented
  /// edge- and vertex-manifold mesh without degenerate or intersecting triangles; they stay as
  /// they are, and come first in Result::triangles, in this order. Their points are never
  /// dropped as near duplicates of others, and need no neighbour list where the mesh closes
  /// round them (all -1).
  std::vector<std::array<int, 3>> mesh;
  /// The caller vouches that no two triangles of `mesh` intersect (it is an earlier result of
  /// this engine on these points), so they are not tested against each other: on a large mesh
  /// that test is most of the cost of resuming. Everything else is still checked.
  bool mesh_trusted = false;
  /// Optional: points of `mesh` that it holds every triangle of, because the rest of their fan
  /// lies outside these points (a part of the cloud meshed and written before, as the tiles of
  /// docs/algorithm.md §9 are). No new triangle uses them.
  std::vector<int> mesh_finished;
  /// Optional: empty, or one per point: where the sensor that saw the point stood, in the
  /// points' frame (clouds merged from several scans, each with its own origin). The mesh
  /// faces the sensors of its points as Parameters::viewpoint faces one (docs/algorithm.md §6).
  /// An entry that is not usablePosition() gives no vote; Parameters::viewpoint, when used,
  /// votes for it instead.
  std::vector<Eigen::Vector3d> viewpoints;
};

/// \brief Hooks into a run.
struct EngineCallbacks {
  ProgressCallback progress;          ///< may be empty
  GrowthObserver* observer = nullptr; ///< may be null; costs nothing when null
};

/// \brief Run the improved IPD region growing. Never throws on bad geometry; see Result::ok.
Result triangulate(EngineInput input, const Parameters& params,
                   const EngineCallbacks& callbacks = {});

/// \brief Checks the parameters; returns an empty string when they are usable.
std::string validateParameters(const Parameters& params);

/// \brief Checks that there are no per-point viewpoints or one per point (EngineInput::viewpoints);
/// returns an empty string when so, else what is wrong.
std::string validateViewpointCount(std::size_t viewpoints, std::size_t points);

} // namespace pcl_ipd
