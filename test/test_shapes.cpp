// Property tests over sampled shapes, sizes and seeds: every output is a clean, oriented
// manifold; clean closed samples give watertight meshes of the right genus.
#include "run_ipd.h"

#include <support/mesh_checker.h>
#include <support/shapes.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <ostream>
#include <string>

namespace pcl_ipd_test {
namespace {

struct Case {
  std::string name;
  std::function<Sample(std::size_t, std::uint64_t)> make;
  std::size_t n;
  std::uint64_t seed;
  double noise = 0; ///< in mean spacings
  Sampling sampling = Sampling::BlueNoise;
};

// gtest prints parameters into test names (and so into ctest's list): keep that readable.
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name << " n=" << c.n << " seed=" << c.seed;
}

std::string caseName(const ::testing::TestParamInfo<Case>& info) {
  std::string s = info.param.name + "_" + std::to_string(info.param.n) + "_seed" +
                  std::to_string(info.param.seed);
  if (info.param.sampling != Sampling::BlueNoise)
    s += std::string("_") + samplingName(info.param.sampling);
  if (info.param.noise > 0) s += "_noise" + std::to_string(int(info.param.noise * 100));
  return s;
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const auto& [name, make] : allSamplers()) {
    for (std::uint64_t seed : {1, 2, 3}) out.push_back({name, make, 3000, seed});
    out.push_back({name, make, 12000, 4});
    out.push_back({name, make, 4000, 5, 0.1});
    out.push_back({name, make, 4000, 6, 0.3});
    // Where a front first met the creases sideways and turned a face over (2 % of the
    // triangles inward, bounded by a long loop, and a spurious handle).
    if (name == "cube") out.push_back({name, make, 40000, 1});
  }
  // Independent random points: clusters, near-coincident pairs and voids of several spacings.
  for (const auto& [name, make] : allSamplers(Sampling::Random)) {
    out.push_back({name, make, 12000, 7, 0, Sampling::Random});
    out.push_back({name, make, 12000, 8, 0.1, Sampling::Random});
  }
  // Scan lines three times farther apart than the points along them.
  for (const auto& [name, make] : allSamplers(Sampling::ScanLines))
    out.push_back({name, make, 12000, 9, 0, Sampling::ScanLines});
  return out;
}

class Shapes : public ::testing::TestWithParam<Case> {};

TEST_P(Shapes, CleanOrientedManifold) {
  const Case& c = GetParam();
  Sample s = c.make(c.n, c.seed);
  if (c.noise > 0) addNoise(s, c.noise, c.seed + 100);
  auto cloud = toCloud(s.points);
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  const IpdRun r = reconstruct<pcl::PointXYZ>(cloud, ipd);
  const Points pts = toPoints(*cloud);
  const MeshReport m = checkMesh(pts, r.triangles);
  const double outward = outwardFraction(pts, r.triangles, s.outward);
  const double used = double(m.vertices_used) / double(pts.size());
  std::printf("[figures] %-28s points %6zu tris %6zu used %.4f comps %zu loops %zu chi %ld "
              "outward %.4f minangle %.1f below10 %.3f\n",
              caseName({c, 0}).c_str(), pts.size(), r.triangles.size(), used, m.components,
              m.boundary_loops, m.euler_characteristic, outward, m.min_angle_deg,
              m.share_below_10deg);

  // Guarantees, on every input.
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  const long genus = (2 * static_cast<long>(m.components) - m.euler_characteristic -
                      static_cast<long>(m.boundary_loops)) /
                     2;
  if (c.sampling == Sampling::ScanLines) {
    // Scan lines: every shape, two close spheres included, keeps its components and genus.
    // Stated tolerances: at most two loops (measured 0-2), five for the two spheres.
    EXPECT_GT(outward, 0.99) << "orientation";
    EXPECT_EQ(m.components, static_cast<std::size_t>(s.components)) << m.summary();
    EXPECT_EQ(genus, s.genus) << m.summary();
    if (s.closed) {
      EXPECT_LE(m.boundary_loops, c.name == "twoSpheres" ? 5u : 2u) << m.summary();
    }
    EXPECT_GT(used, 0.99) << m.summary();
    return;
  }
  if (c.sampling == Sampling::Random) {
    // Every shape, the two spheres 3 spacings apart and the plate 4 spacings thick included:
    // its components and genus exactly, so no bridge and no spurious handle, and few holes.
    // Stated tolerances: clean smooth shapes at most one loop (measured 0-1), two for the two
    // spheres (0-2 on seeds 1-8 of 12k-point samples); the cube's creases up to 4 (measured
    // 0); the plate's rim, 2 spacings in radius, up to 8 (2-5); with 0.1-spacing noise up to 30
    // (measured 12-28; the plate 17-25, and one spurious handle on seeds 1-8, so the noisy
    // plate may have one handle more than the truth).
    const bool plate = c.name == "thinSlab";
    EXPECT_GT(outward, 0.99) << "orientation";
    EXPECT_EQ(m.components, static_cast<std::size_t>(s.components)) << m.summary();
    if (!plate || c.noise == 0) {
      EXPECT_EQ(genus, s.genus) << m.summary();
    } else {
      EXPECT_LE(genus, s.genus + 1) << m.summary();
    }
    const std::size_t holes =
        c.noise > 0 ? 30u
                    : (c.name == "cube" ? 4u : (plate ? 8u : (c.name == "twoSpheres" ? 2u : 1u)));
    if (s.closed) {
      EXPECT_LE(m.boundary_loops, holes) << m.summary();
    }
    // Pleats remeshed around small holes leave a few points out (measured >= 0.983).
    EXPECT_GT(used, c.noise > 0 ? 0.98 : 0.99) << m.summary();
    return;
  }
  // Outward orientation on every shape and noise level (measured >= 99.2 %). Before fans at
  // creases were judged in their fitted plane, a cube's face could come out turned over as a
  // whole: 75 % outward with 0.3-spacing noise, 83-91 % on some clean seeds.
  EXPECT_GT(outward, 0.99) << "orientation";

  if (c.noise > 0.2) return; // heavy noise: only the guarantees
  // Targets on clean (and lightly noisy) closed samples: watertight, right genus, all used.
  // Stated tolerance: one small hole. Measured: none on the cubes, clean or with 0.1-spacing
  // noise; one on a clean 3000-point torus or genus-2 sample (2 of 12 cases, genus still exact)
  // since every triangle is kept from lying over the mesh.
  const bool crease = c.name == "cube";
  const std::size_t hole_tolerance = 1;
  if (s.closed) {
    EXPECT_LE(m.boundary_loops, hole_tolerance) << m.summary();
    EXPECT_EQ(m.components, static_cast<std::size_t>(s.components)) << m.summary();
    EXPECT_EQ(genus, s.genus) << m.summary();
  } else {
    EXPECT_EQ(m.components, 1u) << m.summary();
    EXPECT_EQ(genus, s.genus) << m.summary();
  }
  // The cube's creases leave a few points out where pleats were remeshed (measured >= 0.9936;
  // 0.986 with 0.1-spacing noise).
  EXPECT_GT(used, crease ? (c.noise > 0 ? 0.98 : 0.99) : 0.995) << m.summary();
}

INSTANTIATE_TEST_SUITE_P(All, Shapes, ::testing::ValuesIn(cases()), caseName);

// The topmost point of a noisy surface is its highest spike. Seeded there, a triangle could
// stand steeply across the surface, and the whole mesh face in (before: 0.3 % of the plate's
// triangles outward on seed 13). Seeds now keep to their neighbourhood's plane first
// (docs/algorithm.md §2). No run faces in as a whole; the tolerance is for the plate, 4
// spacings thick, whose growth still turns up to 14 % of it over at this noise (measured
// 86.6-99.9 % outward on these seeds; the cubes 97.3-100 % on seeds 1-20, of which 1-5 run).
TEST(Seeds, NoisyTopsFaceOut) {
  for (const char* name : {"thinSlab", "cube"})
    for (std::uint64_t seed = 1; seed <= (name[0] == 'c' ? 5u : 20u); ++seed) {
      Sample s;
      for (const auto& [shape, make] : allSamplers(Sampling::Random))
        if (shape == name) s = make(3000, seed);
      addNoise(s, 0.3, seed + 100);
      auto cloud = toCloud(s.points);
      pcl::ImprovedIPD<pcl::PointXYZ> ipd;
      const IpdRun r = reconstruct<pcl::PointXYZ>(cloud, ipd);
      const Points pts = toPoints(*cloud);
      EXPECT_TRUE(checkMesh(pts, r.triangles).isCleanManifold());
      EXPECT_GT(outwardFraction(pts, r.triangles, s.outward), name[0] == 'c' ? 0.95 : 0.8)
          << name << " seed " << seed;
    }
}

} // namespace
} // namespace pcl_ipd_test
