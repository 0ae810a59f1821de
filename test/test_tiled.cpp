// Meshing in tiles within a memory limit (pcl_ipd_reconstruct -max_memory, docs/algorithm.md §9):
// the mesh written is a clean oriented manifold on every input however many tiles it is cut
// into, no tile holds more points than the limit allows, the seams leave the topology of one
// run on all points, the output is the same on every run, and bad input or a cancel never
// leaves a file that looks complete.
#include "tiled_reconstruct.h"

#include <pcl_ipd/engine/reconstruct.h>
#include <support/mesh_checker.h>
#include <support/mesh_io.h>
#include <support/scratch.h>
#include <support/shapes.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>


namespace pcl_ipd_test {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  return scratchFile("tiled", name);
}

std::string bytesOf(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Tiled {
  pcl_ipd_cli::TiledReport report;
  Points pts;
  Triangles tris;
  MeshReport mesh;
};

Tiled runTiled(const fs::path& in, std::uint64_t tile_points, const std::string& out_name) {
  Tiled t;
  pcl_ipd_cli::TiledSettings settings;
  settings.tile_points = tile_points;
  const fs::path out = scratch(out_name);
  const std::string problem = pcl_ipd_cli::reconstructTiled(in, out, settings, t.report);
  EXPECT_EQ(problem, "");
  EXPECT_TRUE(readPLY(out, t.pts, t.tris)) << out;
  t.mesh = checkMesh(t.pts, t.tris);
  return t;
}

struct Case {
  std::string shape;
  Sampling sampling;
  std::size_t points;
  std::uint64_t tile_points;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.shape << " " << samplingName(c.sampling) << " " << c.points << " in tiles of "
      << c.tile_points;
}

Sample sampleOf(const Case& c, std::uint64_t seed) {
  if (c.shape == "sphere") return sphere(c.points, seed, 1.0, Eigen::Vector3d::Zero(), c.sampling);
  if (c.shape == "torus") return torus(c.points, seed, 1.0, 0.4, c.sampling);
  if (c.shape == "genus2") return genus2(c.points, seed, c.sampling);
  if (c.shape == "twoSpheres") return twoSpheres(c.points, seed, c.sampling);
  if (c.shape == "planeWithHole") return planeWithHole(c.points, seed, c.sampling);
  return cube(c.points, seed, 1.0, c.sampling);
}

class TiledShapes : public ::testing::TestWithParam<Case> {};

// Every tile within its budget; the whole a clean manifold, every point of the file a vertex.
TEST_P(TiledShapes, CleanManifoldWithinTheBudget) {
  const Case c = GetParam();
  for (const std::uint64_t seed : {1, 2}) {
    const Sample s = sampleOf(c, seed);
    const fs::path in = scratch(c.shape + ".ply");
    ASSERT_TRUE(writeBinaryPLY(in, s.points));
    const Tiled t = runTiled(in, c.tile_points, c.shape + "_out.ply");
    EXPECT_GE(t.report.tiles.size(), 3u);
    EXPECT_LE(t.report.max_loaded, t.report.budget_points);
    EXPECT_EQ(t.pts.size(), s.points.size());
    EXPECT_EQ(t.report.triangles, t.tris.size());
    EXPECT_TRUE(t.mesh.isCleanManifold()) << t.mesh.summary();
    EXPECT_GT(t.report.used, s.points.size() * 99 / 100);
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, TiledShapes,
                         ::testing::Values(Case{"sphere", Sampling::Random, 30000, 6000},
                                           Case{"torus", Sampling::Random, 30000, 6000},
                                           Case{"genus2", Sampling::BlueNoise, 30000, 4000},
                                           Case{"cube", Sampling::Random, 30000, 6000},
                                           Case{"twoSpheres", Sampling::BlueNoise, 30000, 6000},
                                           Case{"planeWithHole", Sampling::Random, 30000, 3000}));

// Seams leave no trace on closed shapes: the topology of the truth, as one run on all points has.
TEST(Tiled, SeamsKeepTheTopologyOfOneRun) {
  for (const Case& c :
       {Case{"sphere", Sampling::Random, 40000, 8000}, Case{"torus", Sampling::Random, 40000, 8000},
        Case{"genus2", Sampling::BlueNoise, 40000, 8000}}) {
    const Sample s = sampleOf(c, 3);
    const fs::path in = scratch(c.shape + "_seams.ply");
    ASSERT_TRUE(writeBinaryPLY(in, s.points));
    const Tiled t = runTiled(in, c.tile_points, c.shape + "_seams_out.ply");
    const pcl_ipd::Result one = pcl_ipd::reconstructPoints(t.pts, {}, {});
    const MeshReport whole = checkMesh(t.pts, one.triangles, false);
    EXPECT_EQ(t.mesh.components, whole.components) << c.shape;
    EXPECT_EQ(t.mesh.genus(), whole.genus()) << c.shape;
    EXPECT_EQ(t.mesh.genus(), s.genus) << c.shape;
    EXPECT_LE(t.mesh.boundary_loops, whole.boundary_loops + 1) << c.shape;
  }
}

// The bundled LiDAR sweep (binary PCD): clean in 2 to 12 tiles. (It holds 5,031 copies of one
// point, which no tile of fewer points can split.)
TEST(Tiled, LidarSweepIsCleanInAnyNumberOfTiles) {
  const fs::path in = fs::path(PCL_IPD_DEMO_DATA_DIR) / "lidar_sweep.pcd";
  for (const std::uint64_t tile : {40000u, 12000u, 6000u}) {
    const Tiled t = runTiled(in, tile, "lidar_out.ply");
    EXPECT_GE(t.report.tiles.size(), 2u);
    EXPECT_LE(t.report.max_loaded, t.report.budget_points);
    EXPECT_TRUE(t.mesh.isCleanManifold()) << tile << ": " << t.mesh.summary();
  }
}

TEST(Tiled, SameFileOnEveryRun) {
  const Sample s = torus(20000, 5, 1.0, 0.4, Sampling::Random);
  const fs::path in = scratch("det.ply");
  ASSERT_TRUE(writeBinaryPLY(in, s.points));
  pcl_ipd_cli::TiledSettings settings;
  settings.tile_points = 5000;
  pcl_ipd_cli::TiledReport a, b;
  ASSERT_EQ(pcl_ipd_cli::reconstructTiled(in, scratch("det_a.ply"), settings, a), "");
  ASSERT_EQ(pcl_ipd_cli::reconstructTiled(in, scratch("det_b.ply"), settings, b), "");
  EXPECT_EQ(bytesOf(scratch("det_a.ply")), bytesOf(scratch("det_b.ply")));
}

// A cancel writes the part made so far, a valid mesh, and says so.
TEST(Tiled, CancelWritesACleanPartialMesh) {
  const Sample s = sphere(30000, 6, 1.0, Eigen::Vector3d::Zero(), Sampling::Random);
  const fs::path in = scratch("cancel.ply");
  ASSERT_TRUE(writeBinaryPLY(in, s.points));
  pcl_ipd_cli::TiledSettings settings;
  settings.tile_points = 6000;
  int calls = 0;
  settings.progress = [&calls](const pcl_ipd::Progress& p) {
    return !(p.stage && std::string(p.stage) == "growth" && ++calls > 6);
  };
  pcl_ipd_cli::TiledReport r;
  ASSERT_EQ(pcl_ipd_cli::reconstructTiled(in, scratch("cancel_out.ply"), settings, r), "");
  EXPECT_TRUE(r.cancelled);
  Points pts;
  Triangles tris;
  ASSERT_TRUE(readPLY(scratch("cancel_out.ply"), pts, tris));
  EXPECT_GT(tris.size(), 0u);
  EXPECT_LT(tris.size(), 2 * s.points.size() - 4);
  EXPECT_TRUE(checkMesh(pts, tris).isCleanManifold());
}

// Files it cannot read in pieces, and limits too small, are errors; no output appears.
TEST(Tiled, BadInputLeavesNoOutput) {
  pcl_ipd_cli::TiledSettings settings;
  settings.max_memory = std::uint64_t{1} << 30;
  pcl_ipd_cli::TiledReport r;
  const fs::path out = scratch("bad_out.ply");
  fs::remove(out);
  EXPECT_NE(pcl_ipd_cli::reconstructTiled(scratch("missing.ply"), out, settings, r), "");
  const fs::path ascii = fs::path(PCL_IPD_DEMO_DATA_DIR) / "bun_zipper.ply";
  EXPECT_NE(pcl_ipd_cli::reconstructTiled(ascii, out, settings, r).find("binary"),
            std::string::npos);
  const fs::path few = scratch("few.ply");
  ASSERT_TRUE(writeBinaryPLY(few, {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)}));
  EXPECT_NE(pcl_ipd_cli::reconstructTiled(few, out, settings, r).find("three"), std::string::npos);
  const Sample s = sphere(5000, 1);
  const fs::path in = scratch("small_limit.ply");
  ASSERT_TRUE(writeBinaryPLY(in, s.points));
  settings.max_memory = 50 << 20;
  EXPECT_NE(pcl_ipd_cli::reconstructTiled(in, out, settings, r).find("too small"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  EXPECT_FALSE(fs::exists(out.string() + ".faces"));
}

// Points that are not finite are kept as vertices (the faces index the file's points) but
// never used.
TEST(Tiled, NonFinitePointsAreVerticesOfNoTriangle) {
  Sample s = sphere(20000, 7, 1.0, Eigen::Vector3d::Zero(), Sampling::Random);
  for (std::size_t i = 0; i < s.points.size(); i += 97) s.points[i].x() = NAN;
  const fs::path in = scratch("nan.ply");
  ASSERT_TRUE(writeBinaryPLY(in, s.points));
  const Tiled t = runTiled(in, 5000, "nan_out.ply");
  EXPECT_EQ(t.report.usable, s.points.size() - (s.points.size() + 96) / 97);
  for (const auto& tri : t.tris)
    for (const int v : tri) EXPECT_TRUE(t.pts[v].allFinite());
  EXPECT_TRUE(checkMesh(t.pts, t.tris).isCleanManifold());
}

} // namespace
} // namespace pcl_ipd_test
