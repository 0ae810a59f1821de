// Tiled meshing (docs/algorithm.md §9). The cloud is cut across its longest axis into slabs of
// equal point counts, from a histogram of one pass over the file. Tile t holds its slab, an
// overlap beyond it (so that the triangles it keeps were made with whole neighbour lists) and
// the rim of tile t-1's mesh. It resumes growth from that rim; it keeps the triangles whose
// centroid lies in its slab, writes those away from the next cut and carries the others into
// tile t+1. The rim's vertices before the plane where the rim begins are finished: the next
// tile adds nothing at them, so all it makes lies beyond that plane, and all that was written
// before it. The file is read once per tile, which costs far less than meshing it, and nothing
// but the rim outlives a tile, so the memory a run needs follows from the tile size alone (and
// one bit a point for the vertices used).
#include "tiled_reconstruct.h"

#include "cli_support.h"
#include "cloud_reader.h"
#include "tile_support.h"

#include <pcl_ipd/engine/nearest_neighbours.h>
#include <pcl_ipd/engine/reconstruct.h>

#include <pcl/PCLPointField.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <utility>

namespace pcl_ipd_cli {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kBins = CloudProfile::kBins;
/// Overlap beyond a slab, in spacings: a k = 30 list reaches about 3, and the triangles growth
/// makes near the end of the points it holds are not those a whole list gives.
constexpr double kOverlapSpacings = 10;
/// Depth of the rim carried from one tile to the next, in spacings: enough for the next tile to
/// resume from a front that lies where its own points are.
constexpr double kCarrySpacings = 3;
/// Triangles this deep beyond the rim are looked at when it is made into one fan per vertex.
constexpr double kZoneSpacings = 12;
/// A tile holds its slab and up to half as much again (overlap and rim).
constexpr double kTileSlack = 1.5;
constexpr std::uint64_t kMinTilePoints = 1000;
/// The program, its libraries and buffers.
constexpr std::uint64_t kFixedBytes = std::uint64_t{96} << 20;

} // namespace

std::string reconstructTiled(const std::string& input, const std::string& output,
                             const TiledSettings& settings, TiledReport& report) {
  report = TiledReport();
  PointSource source;
  if (std::string e = openPointSource({input}, source); !e.empty()) return e;
  const PointRecords& records = source.records[0];
  report.points = records.count;
  const auto scan = [&](const std::function<void(std::uint64_t, const Eigen::Vector3d&)>& f) {
    return scanPoints(source, f, settings.cancel);
  };
  CloudProfile hist;
  if (std::string e = profileCloud(source, hist, settings.cancel); !e.empty()) return e;
  report.usable = hist.usable;
  if (report.usable < 3)
    return "'" + input + "' has fewer than three finite points (" + std::to_string(report.usable) +
           ")";
  report.axis = hist.axis;

  // The tile size from the memory allowed.
  std::uint64_t core = settings.tile_points; // a tile's own slab
  if (core == 0) {
    const std::uint64_t fixed = kFixedBytes + records.count / 8;
    const std::uint64_t least =
        fixed + static_cast<std::uint64_t>(kTileSlack * kMinTilePoints) * kTiledBytesPerPoint;
    if (settings.max_memory < least)
      return "a memory limit of " + std::to_string(settings.max_memory >> 20) +
             " MiB is too small for this cloud: at least " + std::to_string((least >> 20) + 1) +
             " MiB are needed";
    core = static_cast<std::uint64_t>(
        static_cast<double>((settings.max_memory - fixed) / kTiledBytesPerPoint) / kTileSlack);
  }
  core = std::max(core, kMinTilePoints);
  const auto budget = static_cast<std::uint64_t>(kTileSlack * static_cast<double>(core));
  report.budget_points = budget;
  const std::uint64_t tiles = std::max<std::uint64_t>(1, (report.usable + core - 1) / core);
  // Slabs of whole bins, about equal, none above `core` unless one bin is.
  const std::uint64_t share =
      std::min<std::uint64_t>(core, report.usable / tiles + report.usable / tiles / 20 + 1);
  std::vector<int> first_bin{0}; // tile t's slab: bins [first_bin[t], first_bin[t+1])
  std::uint64_t slab = 0;
  for (int b = 0; b < kBins; ++b) {
    if (slab > 0 && slab + hist.count[b] > share) {
      first_bin.push_back(b);
      slab = 0;
    }
    slab += hist.count[b];
    if (hist.count[b] > core)
      report.warnings.push_back("a slab of 1/65536 of the cloud's length holds " +
                                std::to_string(hist.count[b]) +
                                " points, more than a tile may: its tile will use more memory");
  }
  first_bin.push_back(kBins);
  const int tile_count = static_cast<int>(first_bin.size()) - 1;
  const auto cutBefore = [&](int t) { return hist.edge(first_bin[t]); };

  // The spacing at the first cut, for the first overlap; later ones use the tile before.
  double spacing = hist.extent / std::sqrt(static_cast<double>(report.usable));
  if (tile_count > 1) {
    std::vector<double> at_cut;
    if (std::string e = spacingsAtCuts(source, hist, {first_bin[1]}, at_cut, settings.cancel);
        !e.empty())
      return e;
    spacing = at_cut[0];
  }

  FaceStream writer(output);
  if (std::string e = writer.open(); !e.empty()) return e;
  std::vector<bool> used(records.count, false);
  std::vector<Tri> rim;                  // triangles carried into the next tile
  std::vector<std::uint32_t> finished;   // their finished vertices, ascending
  std::vector<std::uint32_t> rim_points; // their vertices, ascending
  double rim_from = -std::numeric_limits<double>::infinity(); // the rim's depth before the cut

  for (int t = 0; t < tile_count; ++t) {
    const auto start = Clock::now();
    const bool last = t + 1 == tile_count;
    const double cut = last ? std::numeric_limits<double>::infinity() : cutBefore(t + 1);
    const double from = t == 0 ? -std::numeric_limits<double>::infinity() : rim_from;
    double to = std::numeric_limits<double>::infinity();
    if (!last) {
      // The slab and the rim are loaded whatever happens (by whole bins, an upper bound); the
      // overlap takes what the budget leaves, up to kOverlapSpacings.
      std::uint64_t held = rim_points.size();
      for (int b = t == 0 ? 0 : hist.bin(from); b < first_bin[t + 1]; ++b) held += hist.count[b];
      const double want = cut + kOverlapSpacings * spacing;
      to = cut;
      if (held > budget)
        report.warnings.push_back("tile " + std::to_string(t + 1) +
                                  ": its slab and rim alone hold " + std::to_string(held) +
                                  " points, more than the limit allows");
      for (int b = first_bin[t + 1]; b < kBins && hist.edge(b) < want; ++b) {
        if (held + hist.count[b] > budget) {
          report.warnings.push_back("tile " + std::to_string(t + 1) + ": the overlap was cut to " +
                                    std::to_string((to - cut) / spacing) +
                                    " spacings to stay within the memory limit");
          break;
        }
        held += hist.count[b];
        to = b + 1 == kBins ? std::numeric_limits<double>::infinity()
                            : std::min(want, hist.edge(b + 1));
      }
    }

    // The rim's points before `from` are not in the slab's range: they are taken by id.
    std::vector<std::uint32_t> ids;
    std::vector<Eigen::Vector3d> pts;
    std::size_t r = 0;
    if (std::string e = scan([&](std::uint64_t i, const Eigen::Vector3d& p) {
          while (r < rim_points.size() && rim_points[r] < i) ++r;
          const double x = p[hist.axis];
          if ((x >= from && x < to) || (r < rim_points.size() && rim_points[r] == i)) {
            ids.push_back(static_cast<std::uint32_t>(i));
            pts.push_back(p);
          }
        });
        !e.empty()) {
      if (!(settings.cancel && settings.cancel->load())) return e;
      report.cancelled = true; // the mesh so far, the rim included, is still written
      for (const Tri& tri : rim)
        if (!writer.add(tri)) return "cannot write '" + output + ".faces' (disk full?)";
      for (const Tri& tri : rim)
        for (const std::uint32_t v : tri) used[v] = true;
      break;
    }
    const auto local = [&ids](std::uint32_t g) {
      return static_cast<int>(std::lower_bound(ids.begin(), ids.end(), g) - ids.begin());
    };
    pcl_ipd::GivenMesh given;
    given.trusted = true; // this engine made them, on these points
    given.triangles.reserve(rim.size());
    for (const Tri& tri : rim)
      given.triangles.push_back({local(tri[0]), local(tri[1]), local(tri[2])});
    for (const std::uint32_t v : finished) given.finished.push_back(local(v));
    const std::vector<Tri> carried_in = std::move(rim);
    rim = {};
    TileStep step;
    step.loaded = ids.size();
    step.given = given.triangles.size();
    report.max_loaded = std::max<std::uint64_t>(report.max_loaded, ids.size());

    pcl_ipd::EngineCallbacks callbacks;
    callbacks.progress = settings.progress;
    pcl_ipd::Result res = pcl_ipd::resumeFromMesh(pts, {}, given, settings.params, callbacks);
    for (const auto& w : res.warnings)
      report.warnings.push_back("tile " + std::to_string(t + 1) + ": " + w);
    if (res.triangles.empty() && !given.triangles.empty() && !res.cancelled)
      return "tile " + std::to_string(t + 1) +
             " could not resume from the one before: " + res.message;
    if (!res.ok && !res.cancelled && res.message.find("memory") != std::string::npos)
      return "tile " + std::to_string(t + 1) + ": " + res.message;
    if (!res.ok && !res.cancelled && !res.message.empty())
      report.warnings.push_back("tile " + std::to_string(t + 1) + ": " + res.message);
    if (res.cancelled && res.triangles.size() < carried_in.size()) {
      // Cancelled before growth: the rim is all this tile has.
      res.triangles.clear();
      for (const Tri& tri : carried_in)
        res.triangles.push_back({local(tri[0]), local(tri[1]), local(tri[2])});
    }
    step.made = res.triangles.size() - std::min(res.triangles.size(), given.triangles.size());
    if (res.mean_spacing > 0) spacing = res.mean_spacing;
    report.cancelled = res.cancelled;
    const bool final_tile = last || res.cancelled;

    std::vector<double> along(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) along[i] = pts[i][hist.axis];
    given = {};
    pts = {};
    // Where the rim begins. It never moves back, so that every point the next tile loads after
    // it is off every triangle written so far.
    const double next_from = std::max(from, cut - kCarrySpacings * spacing);
    RimSplit split;
    if (final_tile)
      split.state.assign(res.triangles.size(), RimSplit::kWritten);
    else if (!splitRim(res.triangles, along, cut, next_from, kZoneSpacings * spacing, split))
      return "tile " + std::to_string(t + 1) + ": no rim could be cut from its mesh";
    for (std::size_t k = 0; k < res.triangles.size(); ++k) {
      const auto& tri = res.triangles[k];
      const Tri g = {ids[tri[0]], ids[tri[1]], ids[tri[2]]};
      if (split.state[k] == RimSplit::kWritten) {
        if (!writer.add(g)) return "cannot write '" + output + ".faces' (disk full?)";
        for (const std::uint32_t v : g) used[v] = true;
        ++step.written;
      } else if (split.state[k] == RimSplit::kCarried) {
        rim.push_back(g);
      }
    }
    finished.clear();
    for (const int v : split.finished) finished.push_back(ids[v]);
    rim_points.clear();
    for (const Tri& tri : rim) rim_points.insert(rim_points.end(), tri.begin(), tri.end());
    std::sort(rim_points.begin(), rim_points.end());
    rim_points.erase(std::unique(rim_points.begin(), rim_points.end()), rim_points.end());
    rim_from = next_from;
    step.spacing = spacing;
    step.cut = cut;
    step.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    report.tiles.push_back(step);
    if (res.cancelled) break;
  }
  report.triangles = writer.count();
  for (const bool u : used) report.used += u;
  used = {};
  // Not cancellable: a cancel asks for the mesh made so far, which this writes.
  return writer.finish(source, "pcl_ipd_reconstruct, tiled");
}

} // namespace pcl_ipd_cli
