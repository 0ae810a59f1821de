#include <pcl_ipd/engine/triangulate.h>

#include <pcl_ipd/engine/index_mapping_observer.h>

#include "engine/blocks.h"
#include "engine/grower.h"
#include "engine/hole_filler.h"
#include "engine/neighbourhood.h"
#include "engine/spatial_order.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <cmath>
#include <limits>
#include <memory>
#include <new>
#include <numeric>
#include <sstream>
#include <utility>

namespace pcl_ipd {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void fillStates(const detail::PreparedCloud& cloud, const detail::MeshState& mesh, bool cancelled,
                Result& r) {
  const int n = static_cast<int>(cloud.pos.size());
  r.states.assign(n, PointState::None);
  for (int v = 0; v < n; ++v) {
    if (!cloud.usable[v]) continue;
    switch (mesh.kind(v)) {
    case detail::VertexKind::Free:
      r.states[v] = PointState::Free;
      break;
    case detail::VertexKind::Fixed:
      r.states[v] = PointState::Fixed;
      break;
    case detail::VertexKind::Front: {
      // Only a cancelled run leaves edges that were never processed.
      const int e = mesh.findEdge(v, mesh.frontOut(v));
      const bool active = mesh.status(e) == detail::EdgeStatus::Active;
      r.states[v] = cancelled && active ? PointState::Front : PointState::Boundary;
      break;
    }
    }
  }
}

// A scan's surface faces its sensor. Growth seeds each component facing it and makes no back
// face (§4 rule 10, §6), and joined blocks face it too (§8); what can still face away is a
// component grown from the sensor's other side of a vertex it shares. A whole component turned
// over stays consistently oriented. Components holding given triangles keep them as they are.
void faceViewpoint(const detail::PreparedCloud& c, std::size_t given, GrowthObserver* observer,
                   Result& r) {
  std::vector<double> vote(r.components, 0.0);
  std::vector<char> fixed(r.components, 0);
  for (std::size_t t = 0; t < r.triangles.size(); ++t) {
    const auto& tri = r.triangles[t];
    const int part = r.part_ids[tri[0]];
    if (t < given) fixed[part] = 1;
    vote[part] += c.sensorVote(tri[0], tri[1], tri[2]);
  }
  for (int p = 0; p < r.components; ++p)
    if (fixed[p] && vote[p] < 0)
      r.warnings.push_back("a given mesh faces away from the sensor; it stays as it is, and "
                           "growth from it makes no back face (docs/algorithm.md §6)");
  std::vector<char> flip(r.components, 0);
  for (int p = 0; p < r.components; ++p) flip[p] = vote[p] < 0 && !fixed[p];
  for (auto& tri : r.triangles) {
    if (!flip[r.part_ids[tri[0]]]) continue;
    if (observer) observer->removed(tri);
    std::swap(tri[1], tri[2]);
    if (observer) observer->triangle(tri, -1, -1);
  }
  for (auto& loop : r.boundary_loops)
    if (!loop.empty() && flip[r.part_ids[loop[0]]]) std::reverse(loop.begin() + 1, loop.end());
}

} // namespace

std::string validateParameters(const Parameters& p) {
  std::ostringstream why;
  if (p.k_nearest < 3 || p.k_nearest > kMaxKNearest)
    why << "k nearest neighbours must be in [3, " << kMaxKNearest << "] (got " << p.k_nearest
        << ")";
  else if (p.energy != EnergyMode::Literal && p.energy != EnergyMode::HalfAngle)
    why << "unknown energy mode " << static_cast<int>(p.energy);
  else if (!(p.theta >= 0 && p.theta < M_PI / 2))
    why << "theta must be in [0, pi/2) radians (got " << p.theta << ")";
  else if (!(p.min_triangle_angle >= 0 && p.min_triangle_angle < M_PI / 3))
    why << "minimum triangle angle must be in [0, pi/3) radians (got " << p.min_triangle_angle
        << ")";
  else if (!(p.max_normal_deviation > 0 && p.max_normal_deviation < M_PI))
    why << "maximum normal deviation must be in (0, pi) radians (got " << p.max_normal_deviation
        << ")";
  else if (!(p.preferred_max_fold > 0 && p.preferred_max_fold < M_PI))
    why << "preferred maximum fold must be in (0, pi) radians (got " << p.preferred_max_fold << ")";
  else if (!(p.max_surface_deviation > 0 && p.max_surface_deviation <= M_PI / 2))
    why << "maximum surface deviation must be in (0, pi/2] radians (got " << p.max_surface_deviation
        << ")";
  else if (p.retry_passes < 0 || p.retry_passes > kMaxRetryPasses)
    why << "retry passes must be in [0, " << kMaxRetryPasses << "] (got " << p.retry_passes << ")";
  else if (p.max_hole_edges < 0 || p.max_hole_edges > kMaxHoleEdges)
    why << "maximum hole size must be in [0, " << kMaxHoleEdges << "] edges (got "
        << p.max_hole_edges << ")";
  else if (p.min_tunnel_edges < 3)
    why << "minimum tunnel outline must be at least 3 edges (got " << p.min_tunnel_edges << ")";
  else if (p.block_points != 0 && (p.block_points < kMinBlockPoints))
    why << "block size must be 0 (one block) or at least " << kMinBlockPoints << " points (got "
        << p.block_points << ")";
  else if (!p.up.allFinite() || !(p.up.stableNorm() > 0))
    why << "up axis must be a finite non-zero vector";
  else if (!p.viewpoint.allFinite() || (p.viewpoint.array().abs() > kMaxCoordinate).any())
    why << "viewpoint must be finite";
  else if (!p.outward_centre.allFinite() || (p.outward_centre.array().abs() > kMaxCoordinate).any())
    why << "outward_centre must be finite";
  else if (p.grid_mode != GridMode::Auto && p.grid_mode != GridMode::Always &&
           p.grid_mode != GridMode::Never)
    why << "unknown grid mode " << static_cast<int>(p.grid_mode);
  else if (!(p.min_view_angle >= 0 && p.min_view_angle < M_PI / 2))
    why << "minimum view angle must be in [0, pi/2) radians (got " << p.min_view_angle << ")";
  else if (!(p.max_depth_jump >= 0 && p.max_depth_jump <= 1))
    why << "maximum depth jump must be in [0, 1] (a fraction of the range; got " << p.max_depth_jump
        << ")";
  else if (!std::all_of(p.max_edge_length.begin(), p.max_edge_length.end(),
                        [](double c) { return c >= 0 && std::isfinite(c); }))
    why << "maximum edge length coefficients must be finite and not negative";
  return why.str();
}

namespace {

// The run proper, on validated input in working order.
Result grow(EngineInput input, const Parameters& params, const EngineCallbacks& callbacks) {
  Result r;
  r.states.assign(input.points.size(), PointState::None);
  r.part_ids.assign(input.points.size(), -1);

  auto t0 = Clock::now();
  detail::PreparedCloud cloud;
  Parameters p = params;
  p.up.stableNormalize(); // any finite non-zero axis, 1e-300 or 1e300 alike
  bool cancelled = false;
  const bool prepared =
      detail::prepareCloud(input, p.k_nearest, cloud, r.message, callbacks.progress, &cancelled);
  const std::vector<detail::Triangle> given = std::move(input.mesh);
  const bool trusted = input.mesh_trusted;
  const std::vector<int> finished = std::move(input.mesh_finished);
  const std::vector<Eigen::Vector3d> viewpoints = std::move(input.viewpoints);
  input = EngineInput(); // the working copy has everything; this is ~170 bytes a point
  r.duplicates = cloud.duplicates;
  r.mean_spacing = cloud.spacing;
  if (prepared && p.use_viewpoint) {
    cloud.has_viewpoint = true;
    cloud.viewpoint = (p.viewpoint - cloud.centre) / cloud.spacing; // working units, as pos
  }
  if (prepared && viewpoints.size() == cloud.pos.size()) {
    cloud.viewpoints.resize(viewpoints.size());
    for (std::size_t v = 0; v < viewpoints.size(); ++v)
      cloud.viewpoints[v] = usablePosition(viewpoints[v])
                                ? Eigen::Vector3d((viewpoints[v] - cloud.centre) / cloud.spacing)
                                : Eigen::Vector3d::Constant(std::nan(""));
  }
  if (prepared && p.use_outward_centre) {
    cloud.has_outward_centre = true;
    cloud.outward_centre = (p.outward_centre - cloud.centre) / cloud.spacing;
  }
  r.times.preparation = since(t0);
  if (cancelled) {
    r.cancelled = true;
    for (std::size_t v = 0; v < cloud.usable.size(); ++v)
      if (cloud.usable[v]) r.states[v] = PointState::Free;
  }
  if (!prepared) return r;
  if (cloud.duplicates > 0)
    r.warnings.push_back(std::to_string(cloud.duplicates) +
                         " duplicate points were ignored (closer to another than 1e-6 times their "
                         "median neighbour distance)");

  t0 = Clock::now();
  // Large clouds are grown in blocks, in parallel, and joined by growth resumed from their
  // meshes (docs/algorithm.md §8); a given mesh is resumed from as it is (§7).
  const std::vector<int> blocks = given.empty() ? detail::planBlocks(cloud, p.block_points)
                                                : std::vector<int>{0, int(cloud.pos.size())};
  detail::BlockMeshes parts;
  if (blocks.size() > 2) {
    parts = detail::growBlocks(cloud, blocks, p, callbacks);
#ifdef __GLIBC__
    // The blocks grew in the worker threads' heaps; what they freed would otherwise stay with
    // the process while the join allocates the whole mesh again (100+ MB at 1M points).
    malloc_trim(0);
#endif
    r.blocks = static_cast<int>(blocks.size()) - 1;
  }
  auto owner = std::make_unique<detail::Grower>(cloud, p, callbacks);
  std::string bad_mesh;
  std::vector<int> covered; // free points on the given mesh, left out
  if (!given.empty()) {
    detail::Grower::Adoption how;
    if (trusted) how.tested = [](int) { return false; };
    how.finished = &finished;
    if (!owner->adopt(given, how, bad_mesh)) {
      r.message = bad_mesh;
      for (std::size_t v = 0; v < cloud.usable.size(); ++v)
        r.states[v] = cloud.usable[v] ? PointState::Free : PointState::None;
      return r;
    }
    // Points on surface the given mesh already holds are left out (docs/algorithm.md §7). They
    // are free, so the adopted mesh does not change; the grower reads the cloud it was given,
    // which now has them unusable and out of every list.
    covered = detail::pointsOnFixedMesh(*owner);
    if (!covered.empty()) {
      detail::dropPoints(cloud, covered);
      r.warnings.push_back(std::to_string(covered.size()) +
                           " points lie on the given mesh and were not meshed again");
    }
  } else if (!parts.triangles.empty()) {
    // Only where two blocks' triangles may meet are they tested; those that do are taken out
    // (and at vertices left with two fans, the smaller ones), and growth fills in after them.
    for (int attempt = 0;; ++attempt) {
      std::vector<int> conflicts;
      detail::Grower::Adoption how;
      how.tested = [&parts](int t) { return parts.contested[t] != 0; };
      how.announce = false;
      how.fixed = false;
      how.conflicts = &conflicts;
      if (owner->adopt(parts.triangles, how, bad_mesh)) break;
      owner = std::make_unique<detail::Grower>(cloud, p, callbacks);
      if (conflicts.empty() || attempt == 2) {
        // Not expected (each block made a manifold, on points of its own); the guarantees come
        // first, so the cloud is grown as one block instead.
        r.warnings.push_back("the blocks could not be joined (" + bad_mesh +
                             "); grown as one block instead");
        if (callbacks.observer)
          for (const auto& t : parts.triangles) callbacks.observer->removed(t);
        r.blocks = 1;
        break;
      }
      detail::dropTriangles(parts, conflicts, static_cast<int>(cloud.pos.size()),
                            callbacks.observer);
    }
    parts = detail::BlockMeshes{{}, {}, parts.cancelled};
  }
  detail::Grower& grower = *owner;
  if (parts.cancelled) grower.cancel();
  if (!grower.reportProgress("growth")) {
    r.cancelled = true;
  } else {
    grower.run();
  }
  r.times.growth = since(t0);

  t0 = Clock::now();
  const bool fill = p.max_hole_edges >= 3;
  if (!grower.cancelled() && fill && grower.reportProgress("holes"))
    r.holes_filled = detail::fillSmallHoles(grower, p.max_hole_edges);
  // Edges from face to face of a plate, then handles, only once holes are closed: loops still
  // open then are rims nothing else can go round, tunnels, or holes that nothing closes
  // (docs/algorithm.md §5-6).
  if (grower.acrossPass() && fill && !grower.cancelled())
    r.holes_filled += detail::fillSmallHoles(grower, p.max_hole_edges);
  if (grower.tunnelPass() && fill && !grower.cancelled())
    r.holes_filled += detail::fillSmallHoles(grower, p.max_hole_edges);
  // Points the growth passed over (noise, pleats remeshed) go into the triangles they lie
  // over, where the rule allows (docs/algorithm.md §6).
  if (!grower.cancelled()) detail::insertFreePoints(grower);
  if (!grower.cancelled()) grower.retireActiveFront();
  r.times.holes = since(t0);

  t0 = Clock::now();
  r.cancelled = grower.cancelled();
  const auto& mesh = grower.mesh();
  std::size_t alive = 0;
  for (std::size_t t = 0; t < mesh.triangles().size(); ++t)
    alive += mesh.alive(static_cast<int>(t));
  r.triangles.reserve(alive); // exact: this is where the run's memory peaks
  for (std::size_t t = 0; t < mesh.triangles().size(); ++t)
    if (mesh.alive(static_cast<int>(t))) r.triangles.push_back(mesh.triangles()[t]);
  fillStates(cloud, mesh, r.cancelled, r);
  for (const int v : covered) r.states[v] = PointState::Free;
  r.components =
      detail::labelComponents(r.triangles, static_cast<int>(r.states.size()), r.part_ids);
  r.boundary_loops = detail::frontLoops(mesh);
  if (cloud.hasSensors()) faceViewpoint(cloud, given.size(), callbacks.observer, r);
  r.times.output = since(t0);

  r.ok = !r.triangles.empty();
  if (r.cancelled)
    r.message = "cancelled by the progress callback; the mesh is partial";
  else if (!r.ok)
    r.message = "no seed triangle found: the points may be collinear, or too sparse for k = " +
                std::to_string(p.k_nearest);
  return r;
}

} // namespace

std::string validateViewpointCount(std::size_t viewpoints, std::size_t points) {
  if (viewpoints == 0 || viewpoints == points) return {};
  return std::to_string(viewpoints) + " viewpoints were given for " + std::to_string(points) +
         " points (none, or one per point)";
}

Result triangulate(EngineInput input, const Parameters& params, const EngineCallbacks& callbacks) {
  Result r;
  r.message = validateParameters(params);
  if (!r.message.empty()) return r;
  if (input.points.size() >= static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    r.message = "too many points (" + std::to_string(input.points.size()) + "; at most " +
                std::to_string(std::numeric_limits<int>::max() - 1) + ")";
    return r;
  }
  if (input.stride < 0 ||
      input.neighbours.size() < input.points.size() * static_cast<std::size_t>(input.stride)) {
    r.message = "inconsistent engine input (neighbour lists do not match the points)";
    return r;
  }
  r.message = validateViewpointCount(input.viewpoints.size(), input.points.size());
  if (!r.message.empty()) return r;
  const auto t0 = Clock::now();
  const detail::SpatialOrder order = detail::mortonOrder(input.points);
  input = detail::toWorkingOrder(std::move(input), order);
  const double ordering = since(t0);
  EngineCallbacks working = callbacks;
  std::unique_ptr<IndexMappingObserver<std::vector<int>>> mapped;
  if (callbacks.observer) {
    mapped =
        std::make_unique<IndexMappingObserver<std::vector<int>>>(*callbacks.observer, order.order);
    working.observer = mapped.get();
  }
  try {
    r = grow(std::move(input), params, working);
  } catch (const std::bad_alloc&) {
    r = Result();
    r.message = "out of memory";
    return r;
  }
  r.times.preparation += ordering;
  const auto t1 = Clock::now();
  detail::toInputOrder(r, order);
  r.times.output += since(t1);
  return r;
}

} // namespace pcl_ipd
