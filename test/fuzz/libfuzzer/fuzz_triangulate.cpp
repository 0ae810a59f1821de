// libFuzzer target: bytes -> parameters (valid or not) and a cloud on an int16 lattice at a
// chosen scale and offset -> pcl_ipd::reconstructPoints. Fails (abort) when the run crashes,
// trips a sanitizer, or returns a mesh the test checker finds unclean.

#include <pcl_ipd/engine/reconstruct.h>

#include <support/mesh_checker.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

namespace {

// Interesting values of every parameter, out-of-range ones included.
constexpr int kInts[] = {3, 4, 8, 30, 50, 500, 501, 2, -1, std::numeric_limits<int>::max()};
constexpr double kAngles[] = {0.0, 1e-3, 0.1, 0.785, 1.5, 3.1, M_PI, -1.0, 1e300};

pcl_ipd::Parameters parameters(const std::uint8_t* b) {
  const auto pick = [](auto& table, std::uint8_t v) {
    return table[v % (sizeof table / sizeof table[0])];
  };
  pcl_ipd::Parameters p;
  // The high bit of each byte keeps the default: most inputs should exercise the geometry.
  if (b[0] & 0x80) p.k_nearest = pick(kInts, b[0]);
  if (b[1] & 0x80) p.theta = pick(kAngles, b[1]);
  if (b[2] & 0x80) p.min_triangle_angle = pick(kAngles, b[2]) / 10;
  if (b[3] & 0x80) p.max_normal_deviation = pick(kAngles, b[3]);
  if (b[4] & 0x80) p.max_surface_deviation = pick(kAngles, b[4]);
  if (b[5] & 0x80) p.max_hole_edges = pick(kInts, b[5]);
  if (b[6] & 0x80) p.min_tunnel_edges = pick(kInts, b[6]);
  if (b[7] & 0x80) p.energy = static_cast<pcl_ipd::EnergyMode>(b[7] % 3);
  return p;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 10) return 0;
  const pcl_ipd::Parameters params = parameters(data);
  constexpr double kScales[] = {1.0 / 256, 1e-9, 1e-3, 1.0, 1e3, 1e30};
  constexpr double kOffsets[] = {0, 1e5, 1e8, -3e7, 1e15};
  const double scale = kScales[data[8] % 6];
  const double offset = kOffsets[data[9] % 5];
  std::vector<Eigen::Vector3d> points;
  for (std::size_t at = 10; at + 6 <= size && points.size() < 1200; at += 6) {
    std::int16_t c[3];
    std::memcpy(c, data + at, sizeof c);
    points.emplace_back(c[0] * scale + offset, c[1] * scale + offset, c[2] * scale);
  }
  const pcl_ipd::Result r = pcl_ipd::reconstructPoints(points, {}, params);
  if (r.states.size() != points.size() || r.part_ids.size() != points.size()) {
    std::fprintf(stderr, "per-point outputs of the wrong size\n");
    std::abort();
  }
  if (r.triangles.empty()) return 0;
  const pcl_ipd_test::MeshReport m = pcl_ipd_test::checkMesh(points, r.triangles);
  if (!m.isCleanManifold() || m.out_of_range_indices) {
    std::fprintf(stderr, "unclean mesh: %s\n", m.summary().c_str());
    std::abort();
  }
  return 0;
}
