#pragma once
// Deterministic inputs shared by the microbenchmarks. Each is built on first use and cached, so
// a filtered run pays only for the inputs its benchmarks need, and never inside a timed loop.

#include "engine/mesh_state.h"
#include "engine/neighbourhood.h"
#include "engine/triangle_grid.h"

#include <pcl_ipd/engine/triangulate.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace pcl_ipd_microbench {

/// The k the engine runs with (Parameters::k_nearest's default, the paper's choice).
constexpr int kEngineK = 30;
/// pcl::ImprovedIPD asks the tree for k + 5 neighbours (the point itself and a few spare for
/// duplicates); the engine inputs below are built the same way.
constexpr int kWrapperStride = kEngineK + 5;
/// The sphere the region, energy and integrity benchmarks grow a patch on.
constexpr std::size_t kPatchPoints = 20000;

/// n points near-uniformly on the unit sphere: a Fibonacci lattice, each point moved
/// tangentially by a seeded jitter of up to 10% of the spacing.
const pcl::PointCloud<pcl::PointXYZ>::Ptr& sphereCloud(std::size_t n);
/// The same points as the engine takes them.
const std::vector<Eigen::Vector3d>& spherePoints(std::size_t n);
/// kNN lists of sphereCloud(n) as pcl::ImprovedIPD hands them to the engine: stride
/// kWrapperStride, the point itself included, unsorted.
const std::vector<int>& sphereNeighbours(std::size_t n);
/// The engine input over spherePoints(n) and sphereNeighbours(n).
pcl_ipd::EngineInput engineInput(std::size_t n);
/// prepareCloud() of engineInput(n), i.e. the working cloud the grower sees.
const pcl_ipd::detail::PreparedCloud& preparedSphere(std::size_t n);

/// A sphere grown about half-way: the engine's growth is cancelled once it has made half the
/// triangles a closed sphere has, and its triangles are replayed (in commit order, which
/// reproduces the grower's mesh state) into a MeshState and a TriangleGrid sized as the grower
/// sizes its own. The open front is where the growth would go on.
struct GrownPatch {
  explicit GrownPatch(std::size_t n);

  const pcl_ipd::detail::PreparedCloud& cloud;
  pcl_ipd::detail::MeshState mesh;
  pcl_ipd::detail::TriangleGrid grid;
  /// Front edges s->t (the triangle still missing on them must traverse s->t).
  std::vector<std::pair<int, int>> front;
  /// Empty when the patch was built as intended; otherwise why not.
  std::string error;
};
/// The patch on preparedSphere(kPatchPoints). Not const: grid queries update visit stamps.
GrownPatch& grownPatch();

/// Uniformly spread picks of `count` out of `size` items (all of them when size <= count), so
/// that sample sets cover the whole patch rather than its first rows.
std::vector<std::size_t> spreadPicks(std::size_t size, std::size_t count);

} // namespace pcl_ipd_microbench
