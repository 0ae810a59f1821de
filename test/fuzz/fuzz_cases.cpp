#include "fuzz_cases.h"

#include <support/mesh_io.h>
#include <support/shapes.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <sys/stat.h>
#include <unistd.h>

namespace pcl_ipd_fuzz {
namespace {

using pcl_ipd_test::Points;

std::string bytesOf(const void* p, std::size_t n) {
  return std::string(static_cast<const char*>(p), n);
}

template <typename T> std::string littleEndian(T v) {
  return bytesOf(&v, sizeof v); // the build machines are little-endian
}

template <typename T> std::string bigEndian(T v) {
  std::string s = littleEndian(v);
  std::reverse(s.begin(), s.end());
  return s;
}

std::string number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

enum class PcdData { Ascii, Binary, Compressed };

std::string pcdHeader(std::size_t points, bool dbl, PcdData data, const std::string& count = "") {
  const std::string n = count.empty() ? std::to_string(points) : count;
  const char* size = dbl ? "8 8 8" : "4 4 4";
  const char* kind = data == PcdData::Ascii    ? "ascii"
                     : data == PcdData::Binary ? "binary"
                                               : "binary_compressed";
  return std::string("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\n") +
         "SIZE " + size + "\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " + n + "\nHEIGHT 1\n" +
         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA " + kind + "\n";
}

// LZF made of literal runs only (control bytes 0..31 copy that many plus one bytes): valid
// input for any LZF decoder, easy to write, and as large as the data.
std::string lzfLiterals(const std::string& raw) {
  std::string out;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t run = std::min<std::size_t>(32, raw.size() - i);
    out += static_cast<char>(run - 1);
    out += raw.substr(i, run);
  }
  return out;
}

std::string pcd(const Points& pts, bool dbl, PcdData data) {
  std::string s = pcdHeader(pts.size(), dbl, data);
  if (data == PcdData::Ascii) {
    for (const auto& p : pts) s += number(p.x()) + " " + number(p.y()) + " " + number(p.z()) + "\n";
    return s;
  }
  std::string raw;
  if (data == PcdData::Binary) {
    for (const auto& p : pts)
      for (int d = 0; d < 3; ++d)
        raw += dbl ? littleEndian(p[d]) : littleEndian(static_cast<float>(p[d]));
    return s + raw;
  }
  for (int d = 0; d < 3; ++d) // field by field, as compressed PCD lays it out
    for (const auto& p : pts)
      raw += dbl ? littleEndian(p[d]) : littleEndian(static_cast<float>(p[d]));
  const std::string packed = lzfLiterals(raw);
  return s + littleEndian(static_cast<std::uint32_t>(packed.size())) +
         littleEndian(static_cast<std::uint32_t>(raw.size())) + packed;
}

enum class PlyFormat { Ascii, Little, Big };

std::string ply(const Points& pts, bool dbl, PlyFormat format, const std::string& count = "",
                bool faces_first = false) {
  const char* f = format == PlyFormat::Ascii    ? "ascii"
                  : format == PlyFormat::Little ? "binary_little_endian"
                                                : "binary_big_endian";
  const char* type = dbl ? "double" : "float";
  std::string s = std::string("ply\nformat ") + f + " 1.0\ncomment pcl_ipd fuzz\n";
  if (faces_first) s += "element face 1\nproperty list uchar int vertex_indices\n";
  s += "element vertex " + (count.empty() ? std::to_string(pts.size()) : count) + "\n";
  s += std::string("property ") + type + " x\nproperty " + type + " y\nproperty " + type + " z\n";
  s += "end_header\n";
  if (faces_first) {
    if (format == PlyFormat::Ascii)
      s += "3 0 1 2\n";
    else {
      s += static_cast<char>(3);
      for (int v = 0; v < 3; ++v)
        s += format == PlyFormat::Little ? littleEndian<std::int32_t>(v)
                                         : bigEndian<std::int32_t>(v);
    }
  }
  for (const auto& p : pts)
    for (int d = 0; d < 3; ++d) {
      if (format == PlyFormat::Ascii)
        s += number(p[d]) + (d == 2 ? "\n" : " ");
      else if (dbl)
        s += format == PlyFormat::Little ? littleEndian(p[d]) : bigEndian(p[d]);
      else
        s += format == PlyFormat::Little ? littleEndian(static_cast<float>(p[d]))
                                         : bigEndian(static_cast<float>(p[d]));
    }
  return s;
}

// s with the first `from` replaced; `from` must be there (the generator's own invariant).
std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  if (at == std::string::npos) {
    std::fprintf(stderr, "fuzz_cases: '%s' not found\n", from.c_str());
    std::abort();
  }
  return s.replace(at, from.size(), to);
}

class Writer {
public:
  Writer(std::string dir, std::vector<Case>& cases) : dir_(std::move(dir)), cases_(cases) {}

  Case& file(const std::string& name, const std::string& ext, const std::string& bytes,
             Expect expect, std::vector<std::string> args = {}) {
    const std::string path = dir_ + "/" + name + "." + ext;
    std::ofstream(path, std::ios::binary) << bytes;
    cases_.push_back({name + "." + ext, path, std::move(args), expect});
    return cases_.back();
  }

  Case& existing(const std::string& name, const std::string& path, Expect expect,
                 std::vector<std::string> args = {}) {
    cases_.push_back({name, path, std::move(args), expect});
    return cases_.back();
  }

  const std::string& dir() const { return dir_; }

private:
  std::string dir_;
  std::vector<Case>& cases_;
};

Points shifted(const Points& pts, const Eigen::Vector3d& by, double scale = 1.0) {
  Points out;
  for (const auto& p : pts) out.push_back(p * scale + by);
  return out;
}

void hostileClouds(Writer& w, std::uint64_t seed) {
  const Points sphere = pcl_ipd_test::sphere(3000, seed).points;
  const Points random = pcl_ipd_test::sphere(3000, seed + 1, 1.0, Eigen::Vector3d::Zero(),
                                             pcl_ipd_test::Sampling::Random)
                            .points;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  struct Cloud {
    std::string name;
    Points pts;
    Expect expect;
  };
  std::vector<Cloud> clouds;
  clouds.push_back({"sphere", sphere, Expect::Mesh});
  clouds.push_back({"random_sphere", random, Expect::Mesh});
  for (const double offset : {1e5, 1e6, 1e7, 1e8})
    clouds.push_back({"offset_" + number(offset),
                      shifted(random, Eigen::Vector3d::Constant(offset)), Expect::Mesh});
  clouds.push_back({"terrain_km_utm",
                    shifted(pcl_ipd_test::planeWithHole(3000, seed).points,
                            Eigen::Vector3d(4.5e5, 5.4e6, 300), 1000.0),
                    Expect::Mesh});
  clouds.push_back({"tiny_scale", shifted(sphere, Eigen::Vector3d::Zero(), 1e-12), Expect::Mesh});
  clouds.push_back({"huge_scale", shifted(sphere, Eigen::Vector3d::Zero(), 1e30), Expect::Mesh});
  for (const double far : {1e15, 1e17, 1e300}) {
    Points p = sphere;
    p.emplace_back(far, -far, far);
    clouds.push_back({"outlier_" + number(far), p, Expect::Mesh});
  }
  {
    Points p;
    for (int c = 0; c < 10; ++c) p.insert(p.end(), sphere.begin(), sphere.end());
    clouds.push_back({"ten_copies", p, Expect::Mesh});
    Points q;
    for (int c = 0; c < 5; ++c)
      for (const auto& s : sphere) q.push_back(s + Eigen::Vector3d::Constant(1e-9 * c));
    clouds.push_back({"near_copies_1e-9", q, Expect::Mesh});
  }
  clouds.push_back({"identical_200k", Points(200000, Eigen::Vector3d(1, 2, 3)), Expect::Error});
  {
    Points p;
    double x = 1e6;
    for (int i = 0; i < 50000; ++i) {
      p.emplace_back(x, 1e6, 1e6);
      if (i % 7 == 0) x = std::nextafter(x, 2e6);
    }
    clouds.push_back({"within_rounding", p, Expect::Error});
  }
  {
    Points line, plane, nanpts, mixed, two, three;
    for (int i = 0; i < 2000; ++i) line.emplace_back(0.01 * i, 0.02 * i, -0.03 * i);
    for (int i = 0; i < 50; ++i)
      for (int j = 0; j < 50; ++j) plane.emplace_back(0.1 * i, 0.1 * j, 0.0);
    nanpts.assign(500, Eigen::Vector3d(nan, 0, inf));
    mixed = sphere;
    for (std::size_t i = 0; i < mixed.size(); i += 3) mixed[i] = Eigen::Vector3d(nan, inf, -inf);
    two = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)};
    three = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)};
    clouds.push_back({"collinear", line, Expect::Either});
    clouds.push_back({"coplanar_grid", plane, Expect::Mesh});
    clouds.push_back({"all_nan", nanpts, Expect::Error});
    clouds.push_back({"third_nan", mixed, Expect::Mesh});
    clouds.push_back({"two_points", two, Expect::Error});
    clouds.push_back({"three_points", three, Expect::Mesh});
  }
  {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    Points ball;
    for (int i = 0; i < 4000; ++i) ball.emplace_back(u(rng), u(rng), u(rng));
    clouds.push_back({"noise_ball", ball, Expect::Mesh});
  }

  // Each cloud in a rotation of formats, doubles where the values need them.
  int turn = 0;
  for (const auto& c : clouds) {
    const bool dbl = c.name.rfind("offset", 0) == 0 || c.name.rfind("terrain", 0) == 0 ||
                     c.name.rfind("within", 0) == 0 || c.name.rfind("near_copies", 0) == 0 ||
                     c.name.rfind("outlier_1e+300", 0) == 0 || c.name.rfind("huge", 0) == 0;
    switch (turn++ % 4) {
    case 0:
      w.file(c.name, "pcd", pcd(c.pts, dbl, PcdData::Binary), c.expect);
      break;
    case 1:
      w.file(c.name, "ply", ply(c.pts, dbl, PlyFormat::Little), c.expect);
      break;
    case 2:
      w.file(c.name, "pcd", pcd(c.pts, dbl, PcdData::Compressed), c.expect);
      break;
    default:
      w.file(c.name, "ply", ply(c.pts, dbl, PlyFormat::Big), c.expect);
    }
  }
}

// Vertices of real meshes, georeferenced, rescaled, noisy, partly copied and cut.
void realShapes(Writer& w, const std::string& data, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  for (const char* name : {"bunny", "fertility", "camelhead", "fandisk", "3holes"}) {
    Points pts;
    pcl_ipd_test::Triangles tris;
    if (!pcl_ipd_test::readOFF(data + "/" + name + ".off", pts, tris)) {
      std::fprintf(stderr, "fuzz_cases: cannot read %s/%s.off\n", data.c_str(), name);
      std::abort();
    }
    const std::string base = name;
    Eigen::Vector3d lo = pts[0], hi = pts[0];
    for (const auto& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const double size = (hi - lo).norm();
    w.file(base + "_utm", "ply",
           ply(shifted(pts, Eigen::Vector3d(6.9e5, 5.3e6, 410)), true, PlyFormat::Little),
           Expect::Mesh);
    w.file(base + "_km", "pcd",
           pcd(shifted(pts, Eigen::Vector3d::Zero(), 1000.0 / size), false, PcdData::Compressed),
           Expect::Mesh);
    Points noisy = pts;
    for (auto& p : noisy) p += 0.002 * size * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    w.file(base + "_noisy", "pcd", pcd(noisy, false, PcdData::Binary), Expect::Mesh);
    Points half;
    for (const auto& p : pts)
      if (p.x() < 0.5 * (lo.x() + hi.x())) half.push_back(p);
    for (std::size_t i = 0; i < half.size(); i += 4) half.push_back(half[i]); // some copies
    w.file(base + "_half_copies", "ply", ply(half, false, PlyFormat::Ascii), Expect::Mesh);
  }
}

void hostileFiles(Writer& w, std::uint64_t seed) {
  const Points pts = pcl_ipd_test::sphere(2000, seed).points;
  const std::string ascii = pcd(pts, false, PcdData::Ascii);
  const std::string binary = pcd(pts, false, PcdData::Binary);
  const std::string compressed = pcd(pts, false, PcdData::Compressed);
  const std::string ply_le = ply(pts, false, PlyFormat::Little);
  const std::string ply_ascii = ply(pts, true, PlyFormat::Ascii);

  w.file("empty", "pcd", "", Expect::Error);
  w.file("empty", "ply", "", Expect::Error);
  w.file("newline", "pcd", "\n", Expect::Error);
  w.file("header_only", "pcd", pcdHeader(1000, false, PcdData::Binary), Expect::Error);
  w.file("header_only", "ply", ply({}, false, PlyFormat::Little, "1000"), Expect::Error);
  // Cuts through the header and the data of each encoding.
  const std::size_t header = ascii.find("DATA");
  for (const double at : {0.1, 0.5, 0.9, 1.0}) {
    const std::string tag = number(at);
    w.file("cut_header_" + tag, "pcd", ascii.substr(0, static_cast<std::size_t>(header * at)),
           Expect::Error);
  }
  for (const double at : {0.3, 0.99}) {
    const std::string tag = number(at);
    const auto cut = [at](const std::string& s) {
      return s.substr(0, static_cast<std::size_t>(static_cast<double>(s.size()) * at));
    };
    w.file("cut_binary_" + tag, "pcd", cut(binary), Expect::Error);
    w.file("cut_compressed_" + tag, "pcd", cut(compressed), Expect::Error);
    w.file("cut_ply_" + tag, "ply", cut(ply_le), Expect::Error);
    w.file("cut_ascii_" + tag, "pcd", cut(ascii), Expect::Either); // whole lines may remain
  }
  // Header counts that lie, with a tiny body.
  for (const std::string count : {"4294967296", "4294967295", "-5", "1000000000",
                                  "99999999999999999999999", "0", "1e9", "0x10", " 12", "3.5"}) {
    w.file("count_pcd_" + count, "pcd",
           pcdHeader(0, false, PcdData::Binary, count) + "0123456789ab", Expect::Error);
    w.file("count_ply_" + count, "ply", ply({}, false, PlyFormat::Little, count) + "0123456789ab",
           Expect::Error);
  }
  w.file("points_not_width", "pcd",
         replaced(binary, "POINTS " + std::to_string(pts.size()),
                  "POINTS " + std::to_string(pts.size() + 1)),
         Expect::Error);
  for (const auto& [from, to] :
       {std::make_pair("SIZE 4 4 4", "SIZE 3 4 4"), std::make_pair("TYPE F F F", "TYPE X F F"),
        std::make_pair("COUNT 1 1 1", "COUNT 0 1 1"),
        std::make_pair("COUNT 1 1 1", "COUNT 4000000000 1 1"),
        std::make_pair("FIELDS x y z", "FIELDS x y"),
        std::make_pair("FIELDS x y z", "FIELDS a b c"), std::make_pair("DATA binary", "DATA zip"),
        std::make_pair("HEIGHT 1", "HEIGHT 0")}) {
    const std::string s = replaced(binary, from, to);
    std::string name = std::string("field_") + to;
    std::replace(name.begin(), name.end(), ' ', '_');
    w.file(name, "pcd", s, Expect::Error);
  }
  {
    // Compressed blocks whose sizes lie, and whose back-references point before the start.
    const std::size_t at = compressed.find("binary_compressed\n") + 18;
    std::string big = compressed, small = compressed, backref = compressed;
    const std::uint32_t huge = 0xfffffff0u;
    big.replace(at, 4, littleEndian(huge));
    small.replace(at + 4, 4, littleEndian(static_cast<std::uint32_t>(12)));
    backref[at + 8] = static_cast<char>(0xe0); // a long back-reference as the first token
    w.file("compressed_size_lies", "pcd", big, Expect::Error);
    w.file("compressed_raw_size_lies", "pcd", small, Expect::Error);
    w.file("compressed_backref", "pcd", backref, Expect::Error);
  }
  w.file("ply_unknown_format", "ply", "ply\nformat binary_middle_endian 1.0\nend_header\n",
         Expect::Error);
  w.file("ply_no_magic", "ply", ply_le.substr(3), Expect::Error);
  w.file("ply_faces_first", "ply", ply(pts, false, PlyFormat::Little, "", true), Expect::Mesh);
  w.file("ply_ascii_double", "ply", ply_ascii, Expect::Mesh);
  w.file("ply_list_x", "ply", replaced(ply_le, "property float x", "property list uchar float x"),
         Expect::Error);
  // Random garbage, and valid files with bytes flipped (header and data).
  std::mt19937_64 rng(seed);
  for (int g = 0; g < 6; ++g) {
    std::string s(64 + rng() % 4096, '\0');
    for (auto& ch : s) ch = static_cast<char>(rng());
    w.file("garbage_" + std::to_string(g), g % 2 ? "ply" : "pcd", s, Expect::Error);
  }
  const std::vector<std::pair<std::string, const std::string*>> bases = {
      {"ascii", &ascii}, {"binary", &binary}, {"compressed", &compressed}, {"ply", &ply_le}};
  for (const auto& [tag, base] : bases)
    for (int m = 0; m < 24; ++m) {
      std::string s = *base;
      const int flips = 1 + static_cast<int>(rng() % 8);
      const std::size_t span = m % 2 ? s.size() : std::min<std::size_t>(s.size(), 300);
      for (int f = 0; f < flips; ++f) s[rng() % span] = static_cast<char>(rng());
      w.file("mutant_" + tag + "_" + std::to_string(m), tag == "ply" ? "ply" : "pcd", s,
             Expect::Either);
    }
  // Things that are not regular files.
  const std::string dir = w.dir() + "/directory.pcd";
  std::filesystem::create_directories(dir);
  w.existing("directory", dir, Expect::Error);
  const std::string fifo = w.dir() + "/fifo.pcd";
  ::mkfifo(fifo.c_str(), 0600);
  w.existing("fifo", fifo, Expect::Error);
  const std::string dev = w.dir() + "/devnull.ply";
  std::error_code ec;
  std::filesystem::create_symlink("/dev/null", dev, ec);
  w.existing("dev_null", dev, Expect::Error);
  w.existing("missing", w.dir() + "/missing.pcd", Expect::Error);
  w.file("wrong_extension", "xyz", ascii, Expect::Error);
}

void hostileOptions(Writer& w, std::uint64_t seed) {
  const Points pts = pcl_ipd_test::sphere(4000, seed).points;
  const std::string path =
      w.file("options_base", "pcd", pcd(pts, false, PcdData::Binary), Expect::Mesh).input;
  const std::vector<std::vector<std::string>> rejected = {{"-k", "2147483647"},
                                                          {"-k", "2147483643"},
                                                          {"-k", "1000000000"},
                                                          {"-k", "-1"},
                                                          {"-k", "0"},
                                                          {"-k", "99999999999999999999"},
                                                          {"-k", "abc"},
                                                          {"-theta", "nan"},
                                                          {"-theta", "inf"},
                                                          {"-theta", "1e308"},
                                                          {"-min_tunnel", "-2147483648"},
                                                          {"-max_hole", "2147483647"},
                                                          {"-retry", "2147483647"},
                                                          {"-k"}};
  int i = 0;
  for (const auto& args : rejected)
    w.existing("option_" + std::to_string(i++), path, Expect::Error, args);
  w.existing("option_k_3999", path, Expect::Error, {"-k", "3999"}); // above the accepted range
  w.existing("option_k_500", path, Expect::Mesh, {"-k", "500"});
  w.existing("option_min_tunnel_max", path, Expect::Mesh, {"-min_tunnel", "2147483647"});
}

void interrupts(Writer& w, std::uint64_t seed) {
  // Large enough that reading alone takes a while: the signal arrives while it reads.
  Points big;
  const Points base = pcl_ipd_test::sphere(20000, seed).points;
  for (int c = 0; c < 50; ++c)
    for (const auto& p : base) big.push_back(p * (1.0 + 0.01 * c));
  const std::string file = pcd(big, false, PcdData::Ascii);
  for (const auto& [sig, name] :
       {std::make_pair(SIGINT, "sigint"), std::make_pair(SIGTERM, "sigterm")}) {
    Case& c = w.file(std::string("interrupt_read_") + name, "pcd", file, Expect::Interrupt);
    c.signal = sig;
    c.signal_delay = 0.05;
  }
  Case& twice =
      w.existing("interrupt_twice", w.dir() + "/interrupt_read_sigterm.pcd", Expect::Interrupt);
  twice.signal = SIGTERM;
  twice.signal_delay = 0.05;
  twice.second_signal = true;
}

} // namespace

std::vector<Case> makeCases(const std::string& dir, const std::string& data, std::uint64_t seed) {
  std::filesystem::create_directories(dir);
  std::vector<Case> cases;
  Writer w(dir, cases);
  hostileFiles(w, seed);
  hostileClouds(w, seed);
  realShapes(w, data, seed);
  hostileOptions(w, seed);
  interrupts(w, seed);
  return cases;
}

} // namespace pcl_ipd_fuzz
