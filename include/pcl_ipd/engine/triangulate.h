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

} // namespace pcl_ipd
