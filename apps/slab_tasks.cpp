// Slabs and seams that do not wait for one another (slab_tasks.h, docs/algorithm.md §12).
//
// Seam j is a band from before() to after() about cut j. Slab s meshes its points with an
// overlap beyond each band, then splits its mesh at each band edge as a tiled run splits at its
// rim (tile_support.h): what has a vertex in the band is either dropped, to be grown again, or
// carried to the seam as its rim, and what is left is written. The seam loads the band's points
// and the two rims and resumes growth from them; the rims' vertices outside the band are
// finished. So every triangle a seam makes has its vertices in the band and lies in it, and
// every written triangle lies outside every band: nothing one task makes can cross, touch or
// pinch what another wrote.
#include "slab_tasks.h"

#include <pcl_ipd/engine/reconstruct.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace pcl_ipd_cli {
namespace {

using Clock = std::chrono::steady_clock;

/// A seam's band reaches this many spacings either side of its cut: wide enough that the rims of
/// its two slabs, a row of triangles across each edge, stay apart. (At 6, the slivers of a
/// random sample reached across: a 120,000-point sphere in 8 slabs kept 2 holes; at 10, none.)
constexpr double kBandSpacings = 10;
/// Triangles this deep before a band's edge are looked at when its rim is made into one fan per
/// vertex (tile_support.h: splitRim() widens it if need be).
constexpr double kZoneSpacings = 12;
/// Room between a band and the next, in spacings of each: a slab thinner than both is merged.
/// (Where the zones of a slab's two rims meet, a triangle both would carry is dropped.)
constexpr double kSlabRoom = 8;

double seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

std::string taskName(const char* what, int i) {
  return std::string(what) + " " + std::to_string(i);
}

/// Opens the plan's files and checks that they are still the ones planned.
std::string openPlanned(const SlabPlan& plan, PointSource& source) {
  if (std::string e = openPointSource(plan.paths, source); !e.empty()) return e;
  if (source.count != plan.points ||
      plan.chunk_range.size() != (source.count + kPointChunk - 1) / kPointChunk)
    return "the input has changed since it was planned";
  return {};
}

/// Whether chunk c holds points in [lo, hi].
bool chunkMeets(const SlabPlan& plan, std::uint64_t c, double lo, double hi) {
  const auto& r = plan.chunk_range[c];
  return r.first <= hi && r.second >= lo;
}

/// The caller's parameters, with the plan's centre for the seeds, unless the caller chose one.
pcl_ipd::Parameters taskParameters(const SlabPlan& plan, pcl_ipd::Parameters params) {
  if (!params.use_outward_centre) {
    params.use_outward_centre = true;
    params.outward_centre = plan.centroid;
  }
  return params;
}

/// The engine's failure as the task's. Running out of memory, or refusing the rims (which the
/// slabs made: a refusal is a bug, or input changed under the run), fails it; what the data
/// alone explains (too few or collinear points in a slab) leaves a warning and what was made.
std::string engineProblem(const pcl_ipd::Result& res, const std::string& task,
                          std::vector<std::string>& warnings) {
  for (const auto& w : res.warnings) warnings.push_back(task + ": " + w);
  if (res.ok || res.cancelled || res.message.empty()) return {};
  if (res.message.rfind("out of memory", 0) == 0 ||
      res.message.find("given mesh") != std::string::npos)
    return task + ": " + res.message;
  warnings.push_back(task + ": " + res.message);
  return {};
}

} // namespace

double Seam::halfWidth() const {
  return kBandSpacings * spacing;
}

bool Seam::inBand(double x) const {
  return x >= before() && x <= after();
}

std::pair<double, double> SlabPlan::slabRange(int s) const {
  // Cut to cut: the band's half on the slab's side (kBandSpacings) is its overlap, so the
  // triangles it carries across the band's edge were made with whole neighbour lists (a k = 30
  // list reaches about 3 spacings).
  const double inf = std::numeric_limits<double>::infinity();
  return {s == 0 ? -inf : seams[s - 1].cut, s + 1 == slabs() ? inf : seams[s].cut};
}

std::string planSlabs(const std::vector<std::string>& paths, std::uint64_t slab_points,
                      SlabPlan& plan, const std::atomic<bool>* cancel) {
  plan = SlabPlan();
  PointSource source;
  if (std::string e = openPointSource(paths, source); !e.empty()) return e;
  plan.paths = paths;
  plan.points = source.count;
  CloudProfile profile;
  if (std::string e = profileCloud(source, profile, cancel); !e.empty()) return e;
  plan.usable = profile.usable;
  plan.axis = profile.axis;
  plan.chunk_range = profile.chunk_range;
  plan.centroid = profile.centroid;
  if (plan.usable < 3)
    return "the input has fewer than three finite points (" + std::to_string(plan.usable) + ")";
  constexpr int kBins = CloudProfile::kBins;

  // Cuts at whole bins, at about equal counts.
  slab_points = std::max<std::uint64_t>(slab_points, 1);
  const std::uint64_t slabs = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(
             std::llround(static_cast<double>(plan.usable) / static_cast<double>(slab_points))));
  std::vector<int> cut_bins;
  std::uint64_t seen = 0;
  for (int b = 0; b < kBins && cut_bins.size() + 1 < slabs; ++b) {
    seen += profile.count[b];
    if (seen >= plan.usable * (cut_bins.size() + 1) / slabs && b + 1 < kBins)
      cut_bins.push_back(b + 1);
  }
  for (int b = 0; b < kBins; ++b)
    if (profile.count[b] > slab_points)
      plan.warnings.push_back("1/65536 of the cloud's length holds " +
                              std::to_string(profile.count[b]) +
                              " points, more than a slab: its slab will be larger");

  std::vector<double> spacings;
  if (std::string e = spacingsAtCuts(source, profile, cut_bins, spacings, cancel); !e.empty())
    return e;
  std::vector<Seam> candidates;
  for (std::size_t j = 0; j < cut_bins.size(); ++j)
    candidates.push_back({profile.edge(cut_bins[j]), spacings[j]});
  // A slab must hold its two bands and room between them; a cut too near the one before (or
  // the cloud's ends) is left out, which merges two slabs.
  const double lo = profile.start, hi = profile.start + profile.extent;
  for (const Seam& seam : candidates) {
    const double reach = seam.halfWidth() + kSlabRoom * seam.spacing;
    const double prev =
        plan.seams.empty() ? lo : plan.seams.back().after() + kSlabRoom * plan.seams.back().spacing;
    if (seam.cut - reach < prev || seam.cut + reach > hi) continue;
    plan.seams.push_back(seam);
  }
  if (plan.seams.size() < candidates.size())
    plan.warnings.push_back(std::to_string(candidates.size() - plan.seams.size()) +
                            " slab(s) too thin for the bands about their cuts were merged");
  // Cuts lie on bin edges, so every bin is in one slab.
  plan.slab_points.assign(plan.slabs(), 0);
  for (int b = 0, s = 0; b < kBins; ++b) {
    while (s + 1 < plan.slabs() && plan.seams[s].cut <= profile.edge(b)) ++s;
    plan.slab_points[s] += profile.count[b];
  }
  return {};
}

std::string meshSlab(const SlabPlan& plan, int s, const pcl_ipd::Parameters& params,
                     const pcl_ipd::EngineCallbacks& callbacks, SlabMesh& out) {
  out = SlabMesh();
  const auto start = Clock::now();
  const std::string task = taskName("slab", s);
  if (s < 0 || s >= plan.slabs()) return task + " is not in the plan";
  PointSource source;
  if (std::string e = openPlanned(plan, source); !e.empty()) return e;
  const auto [from, to] = plan.slabRange(s);
  std::vector<std::uint32_t> ids;
  std::vector<Eigen::Vector3d> pts;
  if (std::string e = scanPoints(
          source,
          [&](std::uint64_t i, const Eigen::Vector3d& p) {
            if (p[plan.axis] >= from && p[plan.axis] < to) {
              ids.push_back(static_cast<std::uint32_t>(i));
              pts.push_back(p);
            }
          },
          nullptr, [&](std::uint64_t c) { return chunkMeets(plan, c, from, to); });
      !e.empty())
    return e;
  out.loaded = pts.size();
  pcl_ipd::Result res =
      pcl_ipd::reconstructPoints(pts, {}, taskParameters(plan, params), callbacks);
  if (std::string e = engineProblem(res, task, out.warnings); !e.empty()) return e;
  out.cancelled = res.cancelled;

  std::vector<double> along(pts.size()), against(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    along[i] = pts[i][plan.axis];
    against[i] = -along[i];
  }
  pts = {};
  // A rim at the band's edge: everything with all its vertices in the band is dropped (the
  // seam grows it anew), what crosses the edge is carried.
  RimSplit after, before;
  const std::size_t n = res.triangles.size();
  after.state.assign(n, RimSplit::kWritten);
  before.state.assign(n, RimSplit::kWritten);
  if (s + 1 < plan.slabs()) {
    const Seam& seam = plan.seams[s];
    if (!splitRim(res.triangles, along, seam.before(), seam.before(), kZoneSpacings * seam.spacing,
                  after))
      return task + ": no rim could be cut from its mesh at seam " + std::to_string(s);
  }
  if (s > 0) {
    const Seam& seam = plan.seams[s - 1];
    if (!splitRim(res.triangles, against, -seam.after(), -seam.after(),
                  kZoneSpacings * seam.spacing, before))
      return task + ": no rim could be cut from its mesh at seam " + std::to_string(s - 1);
  }
  // One state a triangle: written, carried to either seam, or dropped. A rim triangle touching
  // the cut (the slab holds points up to it) or one that both seams would take (a slab thinner
  // than such a triangle) is dropped, so that the two rims of a seam stay on their sides of its
  // cut; then every vertex gets one fan again.
  constexpr char kBefore = 3;
  std::vector<char> state(n, RimSplit::kWritten);
  std::vector<int> touched;
  const double inf = std::numeric_limits<double>::infinity();
  const double after_cut = s + 1 < plan.slabs() ? plan.seams[s].cut : inf;
  const double before_cut = s > 0 ? plan.seams[s - 1].cut : -inf;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& t = res.triangles[k];
    const char a = after.state[k], b = before.state[k];
    if (a == RimSplit::kWritten && b == RimSplit::kWritten) continue;
    const double hi = std::max({along[t[0]], along[t[1]], along[t[2]]});
    const double lo = std::min({along[t[0]], along[t[1]], along[t[2]]});
    if (a == RimSplit::kCarried && b == RimSplit::kWritten && hi < after_cut)
      state[k] = RimSplit::kCarried;
    else if (b == RimSplit::kCarried && a == RimSplit::kWritten && lo > before_cut)
      state[k] = kBefore;
    else
      state[k] = RimSplit::kDropped;
    if (state[k] == RimSplit::kDropped && (a == RimSplit::kCarried || b == RimSplit::kCarried))
      touched.insert(touched.end(), t.begin(), t.end());
  }
  keepOneFan(res.triangles, along.size(), state, std::move(touched));

  const auto global = [&](const std::array<int, 3>& t) -> Tri {
    return {ids[t[0]], ids[t[1]], ids[t[2]]};
  };
  for (std::size_t k = 0; k < n; ++k) {
    const auto& t = res.triangles[k];
    if (state[k] == RimSplit::kWritten)
      out.written.push_back(global(t));
    else if (state[k] == RimSplit::kCarried)
      out.after.triangles.push_back(global(t));
    else if (state[k] == kBefore)
      out.before.triangles.push_back(global(t));
  }
  // A rim's vertices outside its band are finished: the seam adds nothing at them.
  const auto finished = [&](char rim, const Seam& seam, std::vector<std::uint32_t>& to) {
    for (const int v : rimFinished(res.triangles, state, rim, along.size(),
                                   [&](int v) { return !seam.inBand(along[v]); }))
      to.push_back(ids[v]);
  };
  if (s + 1 < plan.slabs()) finished(RimSplit::kCarried, plan.seams[s], out.after.finished);
  if (s > 0) finished(kBefore, plan.seams[s - 1], out.before.finished);
  out.seconds = seconds(start);
  return {};
}

std::string stitchSeam(const SlabPlan& plan, int j, const Rim& left, const Rim& right,
                       const pcl_ipd::Parameters& params, const pcl_ipd::EngineCallbacks& callbacks,
                       SeamMesh& out) {
  out = SeamMesh();
  const auto start = Clock::now();
  const std::string task = taskName("seam", j);
  if (j < 0 || j + 1 >= plan.slabs()) return task + " is not in the plan";
  PointSource source;
  if (std::string e = openPlanned(plan, source); !e.empty()) return e;
  const Seam& seam = plan.seams[j];
  const double lo = seam.before(), hi = seam.after();
  std::vector<std::uint32_t> rim_points;
  for (const Rim* rim : {&left, &right})
    for (const Tri& t : rim->triangles)
      for (const std::uint32_t v : t) {
        if (v >= plan.points) return task + ": a rim triangle indexes no point";
        rim_points.push_back(v);
      }
  std::sort(rim_points.begin(), rim_points.end());
  rim_points.erase(std::unique(rim_points.begin(), rim_points.end()), rim_points.end());
  std::vector<char> rim_chunk(plan.chunk_range.size(), 0);
  for (const std::uint32_t v : rim_points) rim_chunk[v / kPointChunk] = 1;

  std::vector<std::uint32_t> ids;
  std::vector<Eigen::Vector3d> pts;
  std::size_t r = 0;
  if (std::string e = scanPoints(
          source,
          [&](std::uint64_t i, const Eigen::Vector3d& p) {
            while (r < rim_points.size() && rim_points[r] < i) ++r;
            const bool rim = r < rim_points.size() && rim_points[r] == i;
            if (rim || seam.inBand(p[plan.axis])) {
              ids.push_back(static_cast<std::uint32_t>(i));
              pts.push_back(p);
            }
          },
          nullptr, [&](std::uint64_t c) { return rim_chunk[c] || chunkMeets(plan, c, lo, hi); });
      !e.empty())
    return e;
  out.loaded = pts.size();
  if (!std::includes(ids.begin(), ids.end(), rim_points.begin(), rim_points.end()))
    return task + ": a rim vertex is not a usable point of the input";

  // A rim vertex's place among the points loaded (all are there: checked above).
  const auto local = [&ids](std::uint32_t v) {
    return static_cast<int>(std::lower_bound(ids.begin(), ids.end(), v) - ids.begin());
  };
  // Each slab holds its points up to the cut alone, so its rim lies on its side; checked.
  for (const Rim* rim : {&left, &right})
    for (const Tri& t : rim->triangles)
      for (const std::uint32_t v : t)
        if (rim == &left ? !(pts[local(v)][plan.axis] < seam.cut)
                         : !(pts[local(v)][plan.axis] > seam.cut))
          return task + ": the rims of its two slabs cross its cut";

  pcl_ipd::GivenMesh given;
  given.trusted = true; // this engine made them, on these points
  for (const Rim* rim : {&left, &right})
    for (const Tri& t : rim->triangles)
      given.triangles.push_back({local(t[0]), local(t[1]), local(t[2])});
  for (const Rim* rim : {&left, &right})
    for (const std::uint32_t v : rim->finished) {
      if (!std::binary_search(ids.begin(), ids.end(), v))
        return task + ": a finished vertex is on no rim triangle";
      given.finished.push_back(local(v));
    }
  if (pts.size() < 3 && given.triangles.empty()) {
    out.seconds = seconds(start);
    return {};
  }
  pcl_ipd::Result res =
      pcl_ipd::resumeFromMesh(pts, {}, given, taskParameters(plan, params), callbacks);
  if (res.triangles.size() < given.triangles.size() && !res.cancelled)
    return task + " could not resume from its slabs' rims: " + res.message;
  if (std::string e = engineProblem(res, task, out.warnings); !e.empty()) return e;
  out.cancelled = res.cancelled;
  if (res.triangles.size() < given.triangles.size()) res.triangles = given.triangles;
  out.triangles.reserve(res.triangles.size());
  for (const auto& t : res.triangles) out.triangles.push_back({ids[t[0]], ids[t[1]], ids[t[2]]});
  out.seconds = seconds(start);
  return {};
}

} // namespace pcl_ipd_cli
