// The parts of meshing in pieces that the tiled run and the cluster's tasks share
// (tile_support.h).
#include "tile_support.h"

#include "cli_support.h"

#include <pcl_ipd/engine/nearest_neighbours.h>
#include <pcl_ipd/engine/types.h>

#include <pcl/PCLPointField.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include <unistd.h>

namespace pcl_ipd_cli {

std::string openPointSource(const std::vector<std::string>& paths, PointSource& source) {
  source = PointSource();
  if (paths.empty()) return "no input files";
  for (const std::string& path : paths) {
    PointRecords records;
    std::string e;
    switch (formatFromPath(path)) {
    case FileFormat::PCD:
      e = openPCDRecords(path, records);
      break;
    case FileFormat::PLY:
      e = openPLYRecords(path, records);
      break;
    default:
      e = "'" + path + "': only .pcd and .ply files can be read in pieces";
    }
    if (!e.empty()) return e;
    source.paths.push_back(path);
    source.records.push_back(records);
    source.first.push_back(source.count);
    source.count += records.count;
    if (source.count >= static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max()))
      return "the input has more than 2^31 - 1 points; a PLY mesh with int indices holds no more";
    for (int a = 0; a < 3; ++a)
      source.doubles = source.doubles || records.datatype[a] == pcl::PCLPointField::FLOAT64;
  }
  return {};
}

std::string scanPoints(const PointSource& source,
                       const std::function<void(std::uint64_t, const Eigen::Vector3d&)>& each,
                       const std::atomic<bool>* cancel,
                       const std::function<bool(std::uint64_t)>& wanted) {
  const auto visit = [&](std::uint64_t first, const std::vector<double>& xyz) {
    for (std::size_t i = 0; i < xyz.size() / 3; ++i) {
      const Eigen::Vector3d p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      if (pcl_ipd::usablePosition(p)) each(first + i, p);
    }
  };
  const std::uint64_t chunks = (source.count + kPointChunk - 1) / kPointChunk;
  for (std::uint64_t c = 0; c < chunks;) {
    if (wanted && !wanted(c)) {
      ++c;
      continue;
    }
    std::uint64_t d = c + 1; // a run of wanted chunks is read in one go
    while (d < chunks && (!wanted || wanted(d))) ++d;
    const std::uint64_t begin = c * kPointChunk, end = std::min(d * kPointChunk, source.count);
    for (std::size_t f = 0; f < source.paths.size(); ++f) {
      const std::uint64_t lo = source.first[f], hi = lo + source.records[f].count;
      if (hi <= begin || lo >= end) continue;
      const std::uint64_t a = std::max(begin, lo) - lo, b = std::min(end, hi) - lo;
      if (std::string e = forEachPointChunk(
              source.paths[f], source.records[f], kPointChunk,
              [&](std::uint64_t first, const std::vector<double>& xyz) { visit(lo + first, xyz); },
              cancel, a, b);
          !e.empty())
        return e;
    }
    c = d;
  }
  return {};
}

int CloudProfile::bin(double x) const {
  if (!(extent > 0)) return 0;
  const double f = (x - start) / extent * kBins;
  return f <= 0 ? 0 : f >= kBins - 1 ? kBins - 1 : static_cast<int>(f);
}

std::string profileCloud(const PointSource& source, CloudProfile& profile,
                         const std::atomic<bool>* cancel) {
  profile = CloudProfile();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo, sum = Eigen::Vector3d::Zero();
  if (std::string e = scanPoints(
          source,
          [&](std::uint64_t, const Eigen::Vector3d& p) {
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
            sum += p;
            ++profile.usable;
          },
          cancel);
      !e.empty())
    return e;
  if (profile.usable == 0) return {};
  profile.lo = lo;
  profile.hi = hi;
  profile.centroid = sum / static_cast<double>(profile.usable);
  (hi - lo).maxCoeff(&profile.axis);
  profile.start = lo[profile.axis];
  profile.extent = hi[profile.axis] - lo[profile.axis];
  profile.count.assign(CloudProfile::kBins, 0);
  const double inf = std::numeric_limits<double>::infinity();
  profile.chunk_range.assign((source.count + kPointChunk - 1) / kPointChunk, {inf, -inf});
  return scanPoints(
      source,
      [&](std::uint64_t id, const Eigen::Vector3d& p) {
        const double x = p[profile.axis];
        ++profile.count[profile.bin(x)];
        auto& r = profile.chunk_range[id / kPointChunk];
        r.first = std::min(r.first, x);
        r.second = std::max(r.second, x);
      },
      cancel);
}

double medianSpacing(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 2) return 0;
  std::vector<int> nearest;
  pcl_ipd::nearestNeighbours(points, 1, nearest);
  std::vector<double> d;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (nearest[i] >= 0) {
      const double x = (points[i] - points[nearest[i]]).norm();
      if (x > 0) d.push_back(x); // copies say nothing of the spacing
    }
  if (d.empty()) return 0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

std::string spacingsAtCuts(const PointSource& source, const CloudProfile& profile,
                           const std::vector<int>& cut_bins, std::vector<double>& spacings,
                           const std::atomic<bool>* cancel) {
  constexpr std::uint64_t kSample = 20000;
  constexpr int kBins = CloudProfile::kBins;
  const int cuts = static_cast<int>(cut_bins.size());
  spacings.assign(cuts, 0);
  if (cuts == 0) return {};
  // The bins about each cut holding kSample points or more, and every stride-th of their points.
  std::vector<std::vector<int>> bands_at(kBins);
  std::vector<std::uint64_t> stride(cuts, 1);
  // Every stride-th point by a hash of its id, not of its place in the file: a scan stored line
  // by line, thinned in file order, would keep whole lines and read as denser than it is.
  const auto keep = [](std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ull; // splitmix64's finaliser
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
  };
  for (int j = 0; j < cuts; ++j) {
    int a = cut_bins[j], b = cut_bins[j];
    std::uint64_t n = 0;
    while (n < kSample && (a > 0 || b < kBins)) {
      if (a > 0) n += profile.count[--a];
      if (b < kBins) n += profile.count[b++];
    }
    stride[j] = std::max<std::uint64_t>(1, n / kSample);
    for (int k = a; k < b; ++k) bands_at[k].push_back(j);
  }
  std::vector<std::vector<Eigen::Vector3d>> band(cuts);
  if (std::string e = scanPoints(
          source,
          [&](std::uint64_t id, const Eigen::Vector3d& p) {
            for (const int j : bands_at[profile.bin(p[profile.axis])])
              if (keep(id) % stride[j] == 0) band[j].push_back(p);
          },
          cancel);
      !e.empty())
    return e;
  const double fallback =
      profile.extent / std::sqrt(static_cast<double>(std::max<std::uint64_t>(1, profile.usable)));
  for (int j = 0; j < cuts; ++j) {
    // A sample of every stride-th point is that much sparser: spacings go as 1/sqrt(density)
    // on a surface.
    spacings[j] = medianSpacing(band[j]) / std::sqrt(static_cast<double>(stride[j]));
    if (!(spacings[j] > 0)) spacings[j] = fallback;
    band[j] = {};
  }
  return {};
}

std::vector<int> rimFinished(const std::vector<std::array<int, 3>>& tris,
                             const std::vector<char>& state, char rim, std::size_t vertices,
                             const std::function<bool(int)>& outside) {
  std::vector<char> on(vertices, 0);
  for (std::size_t t = 0; t < tris.size(); ++t)
    if (state[t] == rim)
      for (const int v : tris[t]) on[v] = 1;
  std::vector<int> out;
  for (std::size_t v = 0; v < vertices; ++v)
    if (on[v] && outside(static_cast<int>(v))) out.push_back(static_cast<int>(v));
  return out;
}

namespace {

/// The triangles of a piece near its cut (the zone), with what becomes of each, and which of
/// them lie round each vertex.
class RimZone {
public:
  RimZone(const std::vector<std::array<int, 3>>& tris, const std::vector<double>& along,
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
    state_.assign(zone_.size(), RimSplit::kWritten);
  }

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
      if (state_[p->second] != RimSplit::kCarried) continue;
      ++carried;
      const auto& tri = tris_[zone_[p->second]];
      const int s = tri[0] == v ? 0 : tri[1] == v ? 1 : 2;
      const int a = tri[(s + 1) % 3]; // the triangle runs v -> a; its neighbour runs a -> v
      const int before = zoneOfEdge(a, v);
      if (before < 0 || state_[before] != RimSplit::kCarried) ++starts;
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

/// splitRim() within one zone; false when the fans reach beyond it or are not manifold.
bool splitInZone(const std::vector<std::array<int, 3>>& tris, const std::vector<double>& along,
                 double cut, double rim_from, double zone, bool& manifold, RimSplit& out) {
  out.state.assign(tris.size(), RimSplit::kWritten);
  out.finished.clear();
  RimZone rim(tris, along, rim_from - zone);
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
      if (!more) { // its whole fan is not one: not a manifold to cut from
        manifold = false;
        return false;
      }
      changed = true;
    }
  }
  for (std::size_t z = 0; z < rim.size(); ++z)
    out.state[rim.triangle(static_cast<int>(z))] = rim.state(static_cast<int>(z));
  out.finished = rimFinished(tris, out.state, RimSplit::kCarried, along.size(),
                             [&](int v) { return !near(v); });
  return true;
}

/// Widenings of the zone before splitRim() gives up.
constexpr int kZoneTries = 6;

} // namespace

bool splitRim(const std::vector<std::array<int, 3>>& tris, const std::vector<double>& along,
              double cut, double rim_from, double zone, RimSplit& out) {
  bool manifold = true;
  for (int tries = 0; tries < kZoneTries && manifold; ++tries, zone *= 4)
    if (splitInZone(tris, along, cut, rim_from, zone, manifold, out)) return true;
  return false;
}

namespace {

/// The fans the triangles `at` (ids into tris, all at v) make round v, as groups of ids: a
/// triangle (v, a, b) and the one (v, b, c) after it are in one fan.
std::vector<std::vector<int>> fansAt(const std::vector<std::array<int, 3>>& tris, int v,
                                     const std::vector<int>& at) {
  const auto second = [&](int t) { // a, of (v, a, b)
    const auto& x = tris[t];
    return x[0] == v ? x[1] : x[1] == v ? x[2] : x[0];
  };
  const auto third = [&](int t) {
    const auto& x = tris[t];
    return x[0] == v ? x[2] : x[1] == v ? x[0] : x[1];
  };
  std::vector<int> group(at.size(), -1);
  std::vector<std::vector<int>> fans;
  for (std::size_t i = 0; i < at.size(); ++i) {
    if (group[i] >= 0) continue;
    // Back to the fan's first triangle (or once round a closed one), then forwards.
    std::size_t first = i;
    for (std::size_t steps = 0; steps < at.size(); ++steps) {
      std::size_t before = at.size();
      for (std::size_t k = 0; k < at.size(); ++k)
        if (third(at[k]) == second(at[first])) before = k;
      if (before == at.size() || before == i) break;
      first = before;
    }
    fans.emplace_back();
    for (std::size_t k = first; k < at.size() && group[k] < 0;) {
      group[k] = static_cast<int>(fans.size()) - 1;
      fans.back().push_back(at[k]);
      std::size_t next = at.size();
      for (std::size_t m = 0; m < at.size(); ++m)
        if (second(at[m]) == third(at[k])) next = m;
      k = next;
    }
  }
  return fans;
}

} // namespace

void keepOneFan(const std::vector<std::array<int, 3>>& tris, std::size_t vertices,
                std::vector<char>& state, std::vector<int> touched) {
  if (touched.empty()) return;
  // The triangles at each vertex.
  std::vector<std::size_t> start(vertices + 1, 0);
  std::vector<int> at(3 * tris.size());
  for (const auto& x : tris)
    for (const int v : x) ++start[v + 1];
  for (std::size_t v = 0; v < vertices; ++v) start[v + 1] += start[v];
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t t = 0; t < tris.size(); ++t)
    for (const int v : tris[t]) at[fill[v]++] = static_cast<int>(t);
  // Keeps the largest fan (the first of equals) of those `in` at v.
  const auto keepOne = [&](int v, auto in) {
    std::vector<int> mine;
    for (std::size_t k = start[v]; k < start[v + 1]; ++k)
      if (in(at[k])) mine.push_back(at[k]);
    const auto fans = fansAt(tris, v, mine);
    if (fans.size() <= 1) return;
    std::size_t best = 0;
    for (std::size_t f = 1; f < fans.size(); ++f)
      if (fans[f].size() > fans[best].size()) best = f;
    for (std::size_t f = 0; f < fans.size(); ++f)
      if (f != best)
        for (const int t : fans[f]) {
          state[t] = RimSplit::kDropped;
          touched.insert(touched.end(), tris[t].begin(), tris[t].end());
        }
  };
  while (!touched.empty()) {
    const int v = touched.back();
    touched.pop_back();
    keepOne(v, [&](int t) { return state[t] != RimSplit::kDropped; });
    std::vector<char> rims;
    for (std::size_t k = start[v]; k < start[v + 1]; ++k) {
      const char c = state[at[k]];
      if (c != RimSplit::kWritten && c != RimSplit::kDropped &&
          std::find(rims.begin(), rims.end(), c) == rims.end())
        rims.push_back(c);
    }
    for (const char rim : rims) keepOne(v, [&](int t) { return state[t] == rim; });
  }
}

FaceStream::FaceStream(std::string output)
    : output_(std::move(output)), partial_(output_ + ".partial"), faces_path_(output_ + ".faces") {}

FaceStream::~FaceStream() {
  abort();
}

void FaceStream::abort() {
  if (faces_) std::fclose(faces_);
  faces_ = nullptr;
  std::error_code ec;
  std::filesystem::remove(faces_path_, ec);
  if (!done_) std::filesystem::remove(partial_, ec);
}

std::string FaceStream::open() {
  faces_ = std::fopen(faces_path_.c_str(), "wb");
  return faces_ ? std::string() : "cannot write '" + faces_path_ + "': " + std::strerror(errno);
}

namespace {
constexpr std::uint64_t kFaceBytes = 13; // a uchar count and three ints
} // namespace

bool FaceStream::add(const Tri& t) {
  ++count_;
  std::uint8_t rec[kFaceBytes];
  rec[0] = 3;
  for (int s = 0; s < 3; ++s) {
    const std::int32_t v = static_cast<std::int32_t>(t[s]);
    std::memcpy(rec + 1 + 4 * s, &v, 4);
  }
  return std::fwrite(rec, sizeof rec, 1, faces_) == 1;
}

std::string FaceStream::finish(const PointSource& source, const std::string& comment) {
  if (!faces_ || std::fflush(faces_) != 0) return "cannot write '" + faces_path_ + "'";
  std::FILE* out = std::fopen(partial_.c_str(), "wb");
  if (!out) return "cannot write '" + partial_ + "': " + std::strerror(errno);
  const bool doubles = source.doubles;
  const char* type = doubles ? "double" : "float";
  std::fprintf(out,
               "ply\nformat binary_little_endian 1.0\ncomment %s\n"
               "element vertex %llu\nproperty %s x\nproperty %s y\nproperty %s z\n"
               "element face %llu\nproperty list uchar int vertex_indices\nend_header\n",
               comment.c_str(), static_cast<unsigned long long>(source.count), type, type, type,
               static_cast<unsigned long long>(count_));
  bool ok = true;
  std::vector<std::uint8_t> buf;
  std::string e;
  // Every record, usable or not, keeps its place: faces index the points by id.
  for (std::size_t f = 0; f < source.paths.size() && e.empty(); ++f)
    e = forEachPointChunk(source.paths[f], source.records[f], kPointChunk,
                          [&](std::uint64_t, const std::vector<double>& xyz) {
                            buf.resize(xyz.size() * (doubles ? 8 : 4));
                            for (std::size_t i = 0; i < xyz.size(); ++i) {
                              if (doubles) {
                                std::memcpy(buf.data() + 8 * i, &xyz[i], 8);
                              } else {
                                const float v = static_cast<float>(xyz[i]);
                                std::memcpy(buf.data() + 4 * i, &v, 4);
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
  // On disk before it is renamed into place: a crash must not leave a short file looking whole.
  ok = std::fflush(out) == 0 && ::fsync(::fileno(out)) == 0 && ok;
  ok = std::fclose(out) == 0 && ok;
  if (!e.empty()) return e;
  if (!ok) return "cannot write '" + partial_ + "' (disk full?)";
  std::error_code ec;
  std::filesystem::rename(partial_, output_, ec);
  if (ec) return "cannot rename '" + partial_ + "' to '" + output_ + "': " + ec.message();
  done_ = true;
  return {};
}

} // namespace pcl_ipd_cli
