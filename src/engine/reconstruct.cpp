#include <pcl_ipd/engine/reconstruct.h>

#include "engine/mesh_state.h"
#include "engine/resume_crop.h"

#include <pcl_ipd/engine/index_mapping_observer.h>
#include <pcl_ipd/engine/nearest_neighbours.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <numeric>
#include <string>

namespace pcl_ipd {
namespace {

using Clock = std::chrono::steady_clock;

// Neighbours searched beyond k, so that near duplicates (which triangulate() drops) leave
// lists of k.
constexpr int kExtraNeighbours = 5;
// resumeFromMesh(): one in this many points that the given mesh closes round is searched too.
constexpr int kClosedSample = 16;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Engine-local results (indices into kept) back to the caller's indices.
void toCallerIndices(Result&& local, const std::vector<int>& kept, Result& r) {
  r.triangles = std::move(local.triangles);
  for (auto& t : r.triangles)
    for (int& v : t) v = kept[v];
  // A run that failed early (e.g. out of memory) has no per-point outputs.
  if (local.states.size() == kept.size() && local.part_ids.size() == kept.size())
    for (std::size_t i = 0; i < kept.size(); ++i) {
      r.states[kept[i]] = local.states[i];
      r.part_ids[kept[i]] = local.part_ids[i];
    }
  r.boundary_loops = std::move(local.boundary_loops);
  for (auto& loop : r.boundary_loops)
    for (int& v : loop) v = kept[v];
  r.components = local.components;
  r.blocks = local.blocks;
  r.duplicates += local.duplicates;
  r.holes_filled = local.holes_filled;
  r.mean_spacing = local.mean_spacing;
  r.cancelled = local.cancelled;
  r.ok = local.ok;
  r.message = std::move(local.message);
  for (auto& w : local.warnings) r.warnings.push_back(std::move(w));
  r.times.preparation += local.times.preparation;
  r.times.growth = local.times.growth;
  r.times.holes = local.times.holes;
  r.times.output += local.times.output;
}

Result run(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
           const std::vector<Eigen::Vector3d>& viewpoints, const GivenMesh& given,
           const Parameters& params, const EngineCallbacks& callbacks,
           const NeighbourSearch& search, bool may_crop);

// run() on the part of the cloud a trusted mesh leaves open to change (resume_crop.h), the
// result brought back to the whole cloud: the given triangles all, first, then the new ones.
Result runCropped(const std::vector<Eigen::Vector3d>& points,
                  const std::vector<Eigen::Vector3d>& normals,
                  const std::vector<Eigen::Vector3d>& viewpoints, const GivenMesh& given,
                  const detail::ResumeCrop& crop, const std::vector<char>& closed,
                  const Parameters& params, const EngineCallbacks& callbacks) {
  const std::size_t n = points.size();
  std::vector<int> local(n, -1);
  for (std::size_t i = 0; i < crop.points.size(); ++i) local[crop.points[i]] = static_cast<int>(i);
  std::vector<Eigen::Vector3d> pts, nrm, vps;
  pts.reserve(crop.points.size());
  for (const int p : crop.points) pts.push_back(points[p]);
  if (normals.size() == n)
    for (const int p : crop.points) nrm.push_back(normals[p]);
  if (viewpoints.size() == n)
    for (const int p : crop.points) vps.push_back(viewpoints[p]);
  GivenMesh part({}, true, crop.finished);
  part.triangles.reserve(crop.triangles.size());
  for (const int t : crop.triangles) {
    const auto& tri = given.triangles[t];
    part.triangles.push_back({local[tri[0]], local[tri[1]], local[tri[2]]});
  }
  for (const int v : given.finished) // in range: run() checked
    if (local[v] >= 0) part.finished.push_back(local[v]);
  Result c = run(pts, nrm, vps, part, params, callbacks, {}, false);
  // A refusal names triangles and points of the crop: the whole run names the caller's.
  if (c.triangles.size() < part.triangles.size() && !c.cancelled)
    return run(points, normals, viewpoints, given, params, callbacks, {}, false);

  Result r;
  r.states.assign(n, PointState::None);
  r.part_ids.assign(n, -1);
  std::vector<char> cut_off(crop.points.size(), 0); // finished by the crop, not by the caller
  for (const int i : crop.finished) cut_off[i] = 1;
  const bool kept = c.triangles.size() >= part.triangles.size();
  if (kept) {
    r.triangles = given.triangles;
    for (std::size_t t = part.triangles.size(); t < c.triangles.size(); ++t) {
      const auto& tri = c.triangles[t];
      r.triangles.push_back({crop.points[tri[0]], crop.points[tri[1]], crop.points[tri[2]]});
    }
    for (std::size_t p = 0; p < n; ++p)
      if (closed[p]) r.states[p] = PointState::Fixed;
  }
  for (std::size_t i = 0; i < crop.points.size() && c.states.size() == crop.points.size(); ++i)
    if (!cut_off[i]) r.states[crop.points[i]] = c.states[i];
  if (kept) {
    r.components = detail::labelComponents(r.triangles, static_cast<int>(n), r.part_ids);
    // The loops along the crop's own edge are not the mesh's.
    for (auto& loop : c.boundary_loops) {
      if (std::all_of(loop.begin(), loop.end(), [&](int v) { return cut_off[v] != 0; })) continue;
      for (int& v : loop) v = crop.points[v];
      r.boundary_loops.push_back(std::move(loop));
    }
  }
  r.blocks = c.blocks;
  r.duplicates = c.duplicates;
  r.holes_filled = c.holes_filled;
  r.mean_spacing = c.mean_spacing;
  r.cancelled = c.cancelled;
  r.ok = c.ok;
  r.message = std::move(c.message);
  r.warnings = std::move(c.warnings);
  r.times = c.times;
  return r;
}

Result run(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
           const std::vector<Eigen::Vector3d>& viewpoints, const GivenMesh& given,
           const Parameters& params, const EngineCallbacks& callbacks,
           const NeighbourSearch& search, bool may_crop) {
  const std::vector<std::array<int, 3>>& mesh = given.triangles;
  Result r;
  const std::size_t n = points.size();
  r.states.assign(n, PointState::None);
  r.part_ids.assign(n, -1);
  r.message = validateParameters(params);
  if (r.message.empty()) r.message = validateViewpointCount(viewpoints.size(), n);
  if (!r.message.empty()) return r;

  if (n >= static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    r.message = "too many points (" + std::to_string(n) + "; the engine indexes them with int)";
    return r;
  }

  for (const auto& t : mesh)
    for (const int v : t)
      if (v < 0 || static_cast<std::size_t>(v) >= n) {
        r.message = "the given mesh uses point " + std::to_string(v) + ", out of range for " +
                    std::to_string(n) + " points";
        return r;
      }
  // A trusted mesh stays as it is: only its open part and the points it leaves can change.
  // (A caller's search and observer see the whole cloud, so they get the whole run.)
  const bool finished_valid = std::all_of(given.finished.begin(), given.finished.end(), [n](int v) {
    return v >= 0 && static_cast<std::size_t>(v) < n;
  });
  // Which points the mesh closes round: for the crop, and for the engine's own search.
  const std::vector<char> closed =
      mesh.empty() || search ? std::vector<char>() : detail::closedRound(n, mesh);
  if (may_crop && given.trusted && finished_valid && !search && !callbacks.observer &&
      !mesh.empty()) {
    detail::ResumeCrop crop;
    // Enough points that k is never cut down for the crop alone.
    const std::size_t least = 4 * static_cast<std::size_t>(params.k_nearest + kExtraNeighbours + 1);
    if (detail::cropForResume(points, mesh, closed, least, crop))
      return runCropped(points, normals, viewpoints, given, crop, closed, params, callbacks);
  }
  std::vector<char> pinned;
  if (!mesh.empty()) {
    pinned.assign(n, 0);
    for (const auto& t : mesh)
      for (const int v : t) pinned[v] = 1;
  }

  auto t0 = Clock::now();
  PointSelection sel = selectDistinctPoints(points, mesh.empty() ? nullptr : &pinned);
  // The selection takes a while on large clouds: a cancel asked for meanwhile is honoured here.
  if (callbacks.progress) {
    Progress pr;
    pr.stage = "neighbours";
    pr.total = sel.kept.size();
    if (!callbacks.progress(pr)) {
      for (const int v : sel.kept) r.states[v] = PointState::Free;
      r.cancelled = true;
      r.message = "cancelled by the progress callback; the mesh is empty";
      return r;
    }
  }
  const int m = static_cast<int>(sel.kept.size());
  r.duplicates = sel.duplicates;
  if (sel.non_finite > 0)
    r.warnings.push_back(std::to_string(sel.non_finite) +
                         " points with non-finite coordinates (or beyond 1e150) were ignored");
  if (sel.duplicates > 0)
    r.warnings.push_back(std::to_string(sel.duplicates) +
                         " points were exact copies of others and were ignored");
  r.times.preparation = since(t0);
  if (m < 3) {
    r.message = "fewer than three distinct finite points (" + std::to_string(n) + " given, " +
                std::to_string(sel.non_finite) + " non-finite, " + std::to_string(sel.duplicates) +
                " copies)";
    return r;
  }
  Parameters p = params;
  if (p.k_nearest > std::max(3, m - 1)) {
    p.k_nearest = std::max(3, m - 1);
    r.warnings.push_back("k = " + std::to_string(params.k_nearest) + " is more than the " +
                         std::to_string(m - 1) + " other distinct points; using " +
                         std::to_string(p.k_nearest));
  }
  const int stride = std::min(p.k_nearest + kExtraNeighbours, m - 1);

  t0 = Clock::now();
  EngineInput in;
  in.points.resize(m);
  for (int i = 0; i < m; ++i) in.points[i] = points[sel.kept[i]];
  // The given mesh in kept indices; a point that is not kept maps to -1, for the engine to name.
  if (!mesh.empty()) {
    std::vector<int> local(n, -1);
    for (int i = 0; i < m; ++i) local[sel.kept[i]] = i;
    in.mesh.reserve(mesh.size());
    for (const auto& t : mesh) in.mesh.push_back({local[t[0]], local[t[1]], local[t[2]]});
    in.mesh_trusted = given.trusted;
    for (const int v : given.finished)
      in.mesh_finished.push_back(v >= 0 && static_cast<std::size_t>(v) < n ? local[v] : -1);
  }
  bool searched = false;
  if (search) {
    searched = search(sel.kept, stride, in.neighbours);
  } else if (!in.mesh.empty()) {
    // Only the points the mesh leaves open need lists, and every kClosedSample-th other one,
    // so that the spacing is measured on any mesh (a closed one leaves none open).
    std::vector<int> queries;
    for (int i = 0, seen = 0; i < m; ++i)
      if (!closed[sel.kept[i]] || seen++ % kClosedSample == 0) queries.push_back(i);
    in.neighbours.assign(static_cast<std::size_t>(m) * stride, -1);
    const std::vector<char> all(m, 1);
    nearestNeighboursAmong(in.points, all, queries, stride, [&](int q, const int* list, int count) {
      std::copy(list, list + count,
                in.neighbours.begin() + static_cast<std::ptrdiff_t>(queries[q]) * stride);
    });
    searched = true;
  } else {
    searched = nearestNeighbours(in.points, stride, in.neighbours, callbacks.progress);
  }
  r.times.neighbours = since(t0);
  if (!searched) {
    for (const int v : sel.kept) r.states[v] = PointState::Free;
    r.cancelled = true;
    r.message = "cancelled by the progress callback; the mesh is empty";
    return r;
  }
  if (in.neighbours.size() != static_cast<std::size_t>(m) * stride) {
    r.message = "the neighbour search returned " + std::to_string(in.neighbours.size()) +
                " entries, expected " + std::to_string(static_cast<std::size_t>(m) * stride);
    return r;
  }
  in.stride = stride;
  if (normals.size() == n) {
    in.normals.resize(m);
    for (int i = 0; i < m; ++i) in.normals[i] = normals[sel.kept[i]];
  }
  if (viewpoints.size() == n) {
    in.viewpoints.resize(m);
    for (int i = 0; i < m; ++i) in.viewpoints[i] = viewpoints[sel.kept[i]];
  }

  EngineCallbacks local = callbacks;
  std::unique_ptr<IndexMappingObserver<std::vector<int>>> mapped;
  if (callbacks.observer) {
    mapped =
        std::make_unique<IndexMappingObserver<std::vector<int>>>(*callbacks.observer, sel.kept);
    local.observer = mapped.get();
  }
  toCallerIndices(triangulate(std::move(in), p, local), sel.kept, r);
  return r;
}

} // namespace

namespace {

// A hash of a position's bit pattern, with -0 made +0 so that equal points hash alike.
std::uint64_t positionHash(const Eigen::Vector3d& p) {
  std::uint64_t h = 0x9E3779B97F4A7C15ULL;
  for (int d = 0; d < 3; ++d) {
    const double v = p[d] + 0.0;
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    h = (h ^ bits) * 0xFF51AFD7ED558CCDULL;
    h ^= h >> 32;
  }
  // Every bit reaches the low ones the table uses (clouds may vary in one coordinate only).
  h ^= h >> 29;
  h *= 0xC4CEB9FE1A85EC53ULL;
  return h ^ (h >> 32);
}

} // namespace

PointSelection selectDistinctPoints(const std::vector<Eigen::Vector3d>& points,
                                    const std::vector<char>* pinned) {
  PointSelection sel;
  const std::size_t n = points.size();
  std::vector<char> usable(n, 0);
  std::size_t count = 0;
  for (std::size_t p = 0; p < n; ++p) {
    usable[p] = usablePosition(points[p]);
    count += usable[p];
  }
  sel.non_finite = n - count;
  // One pass with an open-addressing table finds the copies (a sort costs a third of a second
  // at a million points). Pinned points go in first, each set in ascending index, so the first
  // of a set of copies to arrive is the one kept.
  std::size_t size = 16;
  while (size < 2 * count) size <<= 1;
  std::vector<int> table(size, -1);
  std::vector<char> kept(n, 0);
  const auto insert = [&](int p) {
    for (std::size_t slot = positionHash(points[p]) & (size - 1);; slot = (slot + 1) & (size - 1)) {
      const int q = table[slot];
      if (q < 0) {
        table[slot] = p;
        kept[p] = 1;
        return;
      }
      if (points[q] == points[p]) {
        ++sel.duplicates;
        return;
      }
    }
  };
  for (int pass = 0; pass < (pinned ? 2 : 1); ++pass)
    for (std::size_t p = 0; p < n; ++p)
      if (usable[p] && (!pinned || ((*pinned)[p] != 0) == (pass == 0))) insert(static_cast<int>(p));
  sel.kept.reserve(count - sel.duplicates);
  for (std::size_t p = 0; p < n; ++p)
    if (kept[p]) sel.kept.push_back(static_cast<int>(p));
  return sel;
}

Result reconstructPoints(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Vector3d>& normals, const Parameters& params,
                         const EngineCallbacks& callbacks, const NeighbourSearch& search) {
  return resumeFromMesh(points, normals, {}, params, callbacks, search, {});
}

Result reconstructPoints(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Vector3d>& normals, const Parameters& params,
                         const EngineCallbacks& callbacks, const NeighbourSearch& search,
                         const std::vector<Eigen::Vector3d>& viewpoints) {
  return resumeFromMesh(points, normals, {}, params, callbacks, search, viewpoints);
}

Result resumeFromMesh(const std::vector<Eigen::Vector3d>& points,
                      const std::vector<Eigen::Vector3d>& normals, const GivenMesh& mesh,
                      const Parameters& params, const EngineCallbacks& callbacks,
                      const NeighbourSearch& search) {
  return resumeFromMesh(points, normals, mesh, params, callbacks, search, {});
}

Result resumeFromMesh(const std::vector<Eigen::Vector3d>& points,
                      const std::vector<Eigen::Vector3d>& normals, const GivenMesh& mesh,
                      const Parameters& params, const EngineCallbacks& callbacks,
                      const NeighbourSearch& search,
                      const std::vector<Eigen::Vector3d>& viewpoints) {
  try {
    return run(points, normals, viewpoints, mesh, params, callbacks, search, true);
  } catch (const std::bad_alloc&) {
    Result r;
    r.message = "out of memory for " + std::to_string(points.size()) + " points";
    r.states.assign(points.size(), PointState::None); // callers may index these per point
    r.part_ids.assign(points.size(), -1);
    return r;
  }
}

} // namespace pcl_ipd
