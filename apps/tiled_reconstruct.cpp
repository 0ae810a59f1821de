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
using Tri = std::array<std::uint32_t, 3>; // indices of points in the file

constexpr std::size_t kChunk = 65536;
constexpr int kBins = 1 << 16;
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
/// The spacing of the first cut is measured on this many points about it.
constexpr std::uint64_t kSpacingSample = 20000;
constexpr std::uint64_t kMinTilePoints = 1000;
/// The program, its libraries and buffers.
constexpr std::uint64_t kFixedBytes = std::uint64_t{96} << 20;

struct Histogram {
  int axis = 0;
  double lo = 0, extent = 0;
  std::vector<std::uint64_t> count = std::vector<std::uint64_t>(kBins, 0);
  int bin(double x) const {
    if (!(extent > 0)) return 0;
    const double f = (x - lo) / extent * kBins;
    return f <= 0 ? 0 : f >= kBins - 1 ? kBins - 1 : static_cast<int>(f);
  }
  double edge(int b) const { return lo + extent * b / kBins; }
};

std::string openRecords(const std::string& path, PointRecords& records) {
  switch (formatFromPath(path)) {
  case FileFormat::PCD:
    return openPCDRecords(path, records);
  case FileFormat::PLY:
    return openPLYRecords(path, records);
  default:
    return "'" + path + "': only .pcd and .ply files can be read in pieces";
  }
}

Eigen::Vector3d pointAt(const std::vector<double>& xyz, std::size_t i) {
  return {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
}

/// Median distance to the nearest other point, over `points` (0 for fewer than two).
double medianSpacing(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 2) return 0;
  std::vector<int> nearest;
  pcl_ipd::nearestNeighbours(points, 1, nearest);
  std::vector<double> d;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (nearest[i] >= 0) d.push_back((points[i] - points[nearest[i]]).norm());
  if (d.empty()) return 0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

/// The triangles of a tile near its far cut (the zone), with what becomes of each, and which of
/// them lie round each vertex.
class RimSplit {
public:
  RimSplit(const std::vector<std::array<int, 3>>& tris, const std::vector<double>& along,
           double zone_lo)
      : tris_(tris) {
    for (std::size_t t = 0; t < tris.size(); ++t) {
      const auto& tri = tris[t];
      if (std::max({along[tri[0]], along[tri[1]], along[tri[2]]}) < zone_lo) continue;
      const int z = static_cast<int>(zone_.size());
      zone_.push_back(static_cast<int>(t));
      for (int s = 0; s < 3; ++s) {
        at_.emplace_back(tri[s], z);
        edge_.emplace_back(key(tri[s], tri[(s + 1) % 3]), z);
      }
    }
    std::sort(at_.begin(), at_.end());
    std::sort(edge_.begin(), edge_.end());
    state_.assign(zone_.size(), kWritten);
  }

  static constexpr char kWritten = 0, kCarried = 1, kDropped = 2;
  std::size_t size() const { return zone_.size(); }
  int triangle(int z) const { return zone_[z]; }
  char& state(int z) { return state_[z]; }

  /// The zone triangles at v.
  std::pair<const std::pair<int, int>*, const std::pair<int, int>*> at(int v) const {
    const auto lo = std::lower_bound(at_.begin(), at_.end(), std::make_pair(v, -1));
    auto hi = lo;
    while (hi != at_.end() && hi->first == v) ++hi;
    return {at_.data() + (lo - at_.begin()), at_.data() + (hi - at_.begin())};
  }

  /// How many separate fans the carried triangles at v make: the number of carried triangles
  /// (v, a, b) whose neighbour before them round v, the one on a -> v, is not carried.
  int fans(int v) const {
    int starts = 0, carried = 0;
    const auto [b, e] = at(v);
    for (auto p = b; p != e; ++p) {
      if (state_[p->second] != kCarried) continue;
      ++carried;
      const auto& tri = tris_[zone_[p->second]];
      const int s = tri[0] == v ? 0 : tri[1] == v ? 1 : 2;
      const int a = tri[(s + 1) % 3]; // the triangle runs v -> a; its neighbour runs a -> v
      const int before = zoneOfEdge(a, v);
      if (before < 0 || state_[before] != kCarried) ++starts;
    }
    return carried > 0 && starts == 0 ? 1 : starts;
  }

private:
  static std::uint64_t key(int a, int b) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
           static_cast<std::uint32_t>(b);
  }
  int zoneOfEdge(int a, int b) const {
    const auto it = std::lower_bound(edge_.begin(), edge_.end(), std::make_pair(key(a, b), -1));
    return it != edge_.end() && it->first == key(a, b) ? it->second : -1;
  }

  const std::vector<std::array<int, 3>>& tris_;
  std::vector<int> zone_;
  std::vector<std::pair<int, int>> at_;             // (vertex, zone triangle)
  std::vector<std::pair<std::uint64_t, int>> edge_; // (directed edge, zone triangle)
  std::vector<char> state_;
};

/// Streams faces to a scratch file beside the output, then writes the PLY.
class MeshWriter {
public:
  explicit MeshWriter(const std::string& output)
      : output_(output), partial_(output + ".partial"), faces_path_(output + ".faces") {}
  ~MeshWriter() {
    if (faces_) std::fclose(faces_);
    std::error_code ec;
    std::filesystem::remove(faces_path_, ec);
    if (!done_) std::filesystem::remove(partial_, ec);
  }

  std::string open() {
    faces_ = std::fopen(faces_path_.c_str(), "wb");
    return faces_ ? std::string() : "cannot write '" + faces_path_ + "': " + std::strerror(errno);
  }

  static constexpr std::uint64_t kFaceBytes = 13; // a uchar count and three ints
  bool add(const Tri& t) {
    ++count_;
    std::uint8_t rec[kFaceBytes];
    rec[0] = 3;
    for (int s = 0; s < 3; ++s) {
      const std::int32_t v = static_cast<std::int32_t>(t[s]);
      std::memcpy(rec + 1 + 4 * s, &v, 4);
    }
    return std::fwrite(rec, sizeof rec, 1, faces_) == 1;
  }
  std::uint64_t count() const { return count_; }

  /// Every point of the input as a vertex, then the faces; renamed into place at the end.
  std::string finish(const std::string& input, const PointRecords& records, bool doubles) {
    if (std::fflush(faces_) != 0) return "cannot write '" + faces_path_ + "'";
    std::FILE* out = std::fopen(partial_.c_str(), "wb");
    if (!out) return "cannot write '" + partial_ + "': " + std::strerror(errno);
    const char* type = doubles ? "double" : "float";
    std::fprintf(out,
                 "ply\nformat binary_little_endian 1.0\ncomment pcl_ipd_reconstruct, tiled\n"
                 "element vertex %llu\nproperty %s x\nproperty %s y\nproperty %s z\n"
                 "element face %llu\nproperty list uchar int vertex_indices\nend_header\n",
                 static_cast<unsigned long long>(records.count), type, type, type,
                 static_cast<unsigned long long>(count_));
    bool ok = true;
    std::vector<std::uint8_t> buf;
    std::string e = forEachPointChunk(
        input, records, kChunk, [&](std::uint64_t, const std::vector<double>& xyz) {
          buf.resize(xyz.size() * (doubles ? 8 : 4));
          for (std::size_t i = 0; i < xyz.size(); ++i) {
            if (doubles) {
              std::memcpy(buf.data() + 8 * i, &xyz[i], 8);
            } else {
              const float f = static_cast<float>(xyz[i]);
              std::memcpy(buf.data() + 4 * i, &f, 4);
            }
          }
          ok = ok && std::fwrite(buf.data(), 1, buf.size(), out) == buf.size();
        });
    std::FILE* in = e.empty() ? std::fopen(faces_path_.c_str(), "rb") : nullptr;
    if (e.empty() && !in) e = "cannot read back '" + faces_path_ + "'";
    if (in) {
      buf.resize(1 << 20);
      std::size_t n;
      std::uint64_t copied = 0;
      while ((n = std::fread(buf.data(), 1, buf.size(), in)) > 0) {
        ok = ok && std::fwrite(buf.data(), 1, n, out) == n;
        copied += n;
      }
      ok = ok && !std::ferror(in) && copied == count_ * kFaceBytes;
      std::fclose(in);
    }
    ok = std::fclose(out) == 0 && ok;
    if (!e.empty()) return e;
    if (!ok) return "cannot write '" + partial_ + "' (disk full?)";
    std::error_code ec;
    std::filesystem::rename(partial_, output_, ec);
    if (ec) return "cannot rename '" + partial_ + "' to '" + output_ + "': " + ec.message();
    done_ = true;
    return {};
  }

private:
  std::string output_, partial_, faces_path_;
  std::FILE* faces_ = nullptr;
  std::uint64_t count_ = 0;
  bool done_ = false;
};

struct Split {
  std::vector<char> state;   ///< per triangle: RimSplit::kWritten, kCarried or kDropped
  std::vector<int> finished; ///< carried vertices the next tile adds nothing at
};

/// The tile's triangles in three: written; carried into the next tile (every one with a vertex
/// at or after `rim_from`, the rim); dropped, to be grown again (those beyond the cut, by their
/// centroid, whose vertices all lie at or after rim_from: the next tile loads those vertices
/// and can grow there anew). Every vertex of the rim gets one fan: a vertex before rim_from
/// takes its whole fan in, one after it gets back the dropped triangles at it. The carried
/// vertices before rim_from are finished: the next tile adds nothing at them, so every triangle
/// it makes lies at or after rim_from, and every one written before it (docs/algorithm.md §9).
/// Returns false when the fans reach beyond the `zone` looked at.
bool splitAtCut(const std::vector<std::array<int, 3>>& tris, const std::vector<double>& along,
                double cut, double rim_from, double zone, Split& out) {
  out.state.assign(tris.size(), RimSplit::kWritten);
  out.finished.clear();
  RimSplit rim(tris, along, rim_from - zone);
  const auto near = [&](int v) { return along[v] >= rim_from; };
  for (std::size_t z = 0; z < rim.size(); ++z) {
    const auto& t = tris[rim.triangle(static_cast<int>(z))];
    const bool all = near(t[0]) && near(t[1]) && near(t[2]);
    if (all && (along[t[0]] + along[t[1]] + along[t[2]]) / 3 >= cut)
      rim.state(static_cast<int>(z)) = RimSplit::kDropped;
    else if (near(t[0]) || near(t[1]) || near(t[2]))
      rim.state(static_cast<int>(z)) = RimSplit::kCarried;
  }
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<int> vertices;
    for (std::size_t z = 0; z < rim.size(); ++z)
      if (rim.state(static_cast<int>(z)) == RimSplit::kCarried)
        for (const int v : tris[rim.triangle(static_cast<int>(z))]) vertices.push_back(v);
    std::sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    for (const int v : vertices) {
      if (rim.fans(v) <= 1) continue;
      // Only a vertex within the zone has all its triangles in it.
      if (along[v] < rim_from - zone) return false;
      const auto [b, e] = rim.at(v);
      bool more = false;
      for (auto p = b; p != e; ++p) {
        more = more || rim.state(p->second) != RimSplit::kCarried;
        rim.state(p->second) = RimSplit::kCarried;
      }
      if (!more) return false; // its whole fan is not one: not a manifold to cut from
      changed = true;
    }
  }
  std::vector<char> carried_at(along.size(), 0);
  for (std::size_t z = 0; z < rim.size(); ++z) {
    out.state[rim.triangle(static_cast<int>(z))] = rim.state(static_cast<int>(z));
    if (rim.state(static_cast<int>(z)) == RimSplit::kCarried)
      for (const int v : tris[rim.triangle(static_cast<int>(z))]) carried_at[v] = 1;
  }
  for (std::size_t v = 0; v < along.size(); ++v)
    if (carried_at[v] && !near(static_cast<int>(v))) out.finished.push_back(static_cast<int>(v));
  return true;
}

} // namespace

std::string reconstructTiled(const std::string& input, const std::string& output,
                             const TiledSettings& settings, TiledReport& report) {
  report = TiledReport();
  PointRecords records;
  if (std::string e = openRecords(input, records); !e.empty()) return e;
  report.points = records.count;
  if (records.count >= static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max()))
    return "'" + input + "' has " + std::to_string(records.count) +
           " points; a PLY mesh with int indices holds at most 2^31 - 1";

  // Pass 1: the extent, for the histogram of pass 2.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  const auto scan = [&](const std::function<void(std::uint64_t, const Eigen::Vector3d&)>& f) {
    return forEachPointChunk(
        input, records, kChunk,
        [&](std::uint64_t first, const std::vector<double>& xyz) {
          for (std::size_t i = 0; i < xyz.size() / 3; ++i) {
            const Eigen::Vector3d p = pointAt(xyz, i);
            if (pcl_ipd::usablePosition(p)) f(first + i, p);
          }
        },
        settings.cancel);
  };
  if (std::string e = scan([&](std::uint64_t, const Eigen::Vector3d& p) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
        ++report.usable;
      });
      !e.empty())
    return e;
  if (report.usable < 3)
    return "'" + input + "' has fewer than three finite points (" + std::to_string(report.usable) +
           ")";
  Histogram hist;
  (hi - lo).maxCoeff(&hist.axis);
  report.axis = hist.axis;
  hist.lo = lo[hist.axis];
  hist.extent = hi[hist.axis] - lo[hist.axis];
  if (std::string e = scan(
          [&](std::uint64_t, const Eigen::Vector3d& p) { ++hist.count[hist.bin(p[hist.axis])]; });
      !e.empty())
    return e;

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
  double spacing = 0;
  if (tile_count > 1) {
    int a = first_bin[1], b = first_bin[1];
    std::uint64_t n = 0;
    while (n < kSpacingSample && (a > 0 || b < kBins)) {
      if (a > 0) n += hist.count[--a];
      if (b < kBins) n += hist.count[b++];
    }
    std::vector<Eigen::Vector3d> band;
    if (std::string e = scan([&](std::uint64_t, const Eigen::Vector3d& p) {
          const int k = hist.bin(p[hist.axis]);
          if (k >= a && k < b) band.push_back(p);
        });
        !e.empty())
      return e;
    spacing = medianSpacing(band);
  }
  if (!(spacing > 0)) spacing = hist.extent / std::sqrt(static_cast<double>(report.usable));

  MeshWriter writer(output);
  if (std::string e = writer.open(); !e.empty()) return e;
  std::vector<bool> used(records.count, false);
  std::vector<Tri> rim;                  // triangles carried into the next tile
  std::vector<std::uint32_t> finished;   // their finished vertices, ascending
  std::vector<std::uint32_t> rim_points; // their vertices, ascending
  double rim_from = -std::numeric_limits<double>::infinity(); // the rim's depth before the cut
  bool doubles = false;
  for (int a = 0; a < 3; ++a)
    doubles = doubles || records.datatype[a] == pcl::PCLPointField::FLOAT64;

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
    Split split;
    if (final_tile) {
      split.state.assign(res.triangles.size(), RimSplit::kWritten);
    } else {
      double zone = kZoneSpacings * spacing;
      int tries = 0;
      while (!splitAtCut(res.triangles, along, cut, next_from, zone, split) && ++tries < 6)
        zone *= 4;
      if (tries == 6)
        return "tile " + std::to_string(t + 1) + ": no rim could be cut from its mesh";
    }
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
  return writer.finish(input, records, doubles);
}

} // namespace pcl_ipd_cli
