// Slab and seam tasks (apps/slab_tasks.h, docs/algorithm.md §12), run here one after another as
// pcl_ipd.distributed runs them on a cluster: the mesh they make together is a clean oriented
// manifold on shapes, samplings and the LiDAR sweep, however many slabs; on smooth closed shapes
// it keeps the topology of one run on all points; no task loads much more than its slab; and each
// task's result depends on the plan alone.
#include "slab_tasks.h"

#include <pcl_ipd/engine/reconstruct.h>
#include <support/mesh_checker.h>
#include <support/mesh_io.h>
#include <support/scratch.h>
#include <support/shapes.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>


namespace pcl_ipd_test {
namespace {

namespace fs = std::filesystem;
using pcl_ipd_cli::SlabPlan;

fs::path scratch(const std::string& name) {
  return scratchFile("slabs", name);
}

struct SlabRun {
  SlabPlan plan;
  Triangles tris;
  std::uint64_t max_loaded = 0;
  std::vector<pcl_ipd_cli::SlabMesh> slabs;
};

// Every slab, then every seam (in `seam_order`, default ascending), the faces in the order
// pcl_ipd.distributed writes them: slab 0, seam 0, slab 1, ...
SlabRun runTasks(const std::vector<std::string>& paths, std::uint64_t slab_points,
                 bool reverse_seams = false) {
  SlabRun run;
  EXPECT_EQ(pcl_ipd_cli::planSlabs(paths, slab_points, run.plan), "");
  const int n = run.plan.slabs();
  run.slabs.resize(n);
  for (int s = 0; s < n; ++s) {
    EXPECT_EQ(pcl_ipd_cli::meshSlab(run.plan, s, {}, {}, run.slabs[s]), "") << s;
    run.max_loaded = std::max(run.max_loaded, run.slabs[s].loaded);
  }
  std::vector<pcl_ipd_cli::SeamMesh> seams(n - 1);
  for (int k = 0; k + 1 < n; ++k) {
    const int j = reverse_seams ? n - 2 - k : k;
    EXPECT_EQ(pcl_ipd_cli::stitchSeam(run.plan, j, run.slabs[j].after, run.slabs[j + 1].before, {},
                                      {}, seams[j]),
              "")
        << j;
    run.max_loaded = std::max(run.max_loaded, seams[j].loaded);
  }
  const auto add = [&run](const std::vector<pcl_ipd_cli::Tri>& tris) {
    for (const auto& t : tris)
      run.tris.push_back({static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2])});
  };
  for (int s = 0; s < n; ++s) {
    add(run.slabs[s].written);
    if (s + 1 < n) add(seams[s].triangles);
  }
  return run;
}

Sample shapeSample(const std::string& shape, std::size_t n, std::uint64_t seed, Sampling sampling) {
  if (shape == "sphere") return sphere(n, seed, 1.0, Eigen::Vector3d::Zero(), sampling);
  if (shape == "torus") return torus(n, seed, 1.0, 0.4, sampling);
  if (shape == "genus2") return genus2(n, seed, sampling);
  if (shape == "planeWithHole") return planeWithHole(n, seed, sampling);
  if (shape == "twoSpheres") return twoSpheres(n, seed, sampling);
  return cube(n, seed, 1.0, sampling);
}

struct Case {
  std::string shape;
  Sampling sampling;
  std::size_t points;
  std::uint64_t slab_points;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.shape << " " << samplingName(c.sampling) << " " << c.points << " in slabs of "
      << c.slab_points;
}

class SlabShapes : public ::testing::TestWithParam<Case> {};

TEST_P(SlabShapes, CleanManifoldAndEveryTaskWithinItsSlab) {
  const Case c = GetParam();
  for (const std::uint64_t seed : {1, 2}) {
    const Sample s = shapeSample(c.shape, c.points, seed, c.sampling);
    const fs::path in = scratch(c.shape + ".ply");
    ASSERT_TRUE(writeBinaryPLY(in, s.points));
    const SlabRun run = runTasks({in}, c.slab_points);
    EXPECT_GE(run.plan.slabs(), 3);
    const MeshReport mesh = checkMesh(s.points, run.tris);
    EXPECT_TRUE(mesh.isCleanManifold()) << mesh.summary();
    EXPECT_GT(mesh.vertices_used, s.points.size() * 99 / 100) << mesh.summary();
    // A task holds its slab (two, where a thin one was merged) and a few spacings more.
    EXPECT_LE(run.max_loaded, 2.5 * c.slab_points) << run.max_loaded;
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, SlabShapes,
                         ::testing::Values(Case{"sphere", Sampling::Random, 40000, 8000},
                                           Case{"torus", Sampling::Random, 40000, 8000},
                                           Case{"genus2", Sampling::BlueNoise, 40000, 8000},
                                           Case{"cube", Sampling::Random, 40000, 8000},
                                           Case{"twoSpheres", Sampling::BlueNoise, 40000, 8000},
                                           Case{"planeWithHole", Sampling::Random, 40000, 6000}));

TEST(Slabs, SeamsKeepTheTopologyOfOneRun) {
  for (const std::string shape : {"sphere", "torus", "genus2"}) {
    const Sample s = shapeSample(shape, 60000, 3, Sampling::Random);
    const fs::path in = scratch(shape + "_seams.ply");
    ASSERT_TRUE(writeBinaryPLY(in, s.points));
    const SlabRun run = runTasks({in}, 12000);
    const MeshReport mesh = checkMesh(s.points, run.tris, false);
    const pcl_ipd::Result one = pcl_ipd::reconstructPoints(s.points, {}, {});
    const MeshReport whole = checkMesh(s.points, one.triangles, false);
    EXPECT_EQ(mesh.components, whole.components) << shape;
    EXPECT_EQ(mesh.genus(), s.genus) << shape << ": " << mesh.summary();
    EXPECT_LE(mesh.boundary_loops, whole.boundary_loops + 1) << shape << ": " << mesh.summary();
  }
}

TEST(Slabs, LidarSweepIsCleanInAnyNumberOfSlabs) {
  const std::string in = fs::path(PCL_IPD_DEMO_DATA_DIR) / "lidar_sweep.pcd";
  Points pts;
  for (const std::uint64_t slab : {30000u, 12000u}) {
    const SlabRun run = runTasks({in}, slab);
    EXPECT_GE(run.plan.slabs(), 2);
    if (pts.empty()) {
      // The points in id order, as the tasks number them.
      pcl_ipd_cli::PointSource source;
      ASSERT_EQ(pcl_ipd_cli::openPointSource({in}, source), "");
      pts.assign(source.count, Eigen::Vector3d::Constant(std::nan("")));
      ASSERT_EQ(pcl_ipd_cli::scanPoints(
                    source, [&](std::uint64_t i, const Eigen::Vector3d& p) { pts[i] = p; }),
                "");
    }
    const MeshReport mesh = checkMesh(pts, run.tris);
    EXPECT_TRUE(mesh.isCleanManifold()) << slab << ": " << mesh.summary();
  }
}

// Tasks depend on the plan alone: seams stitched in either order give the same faces, and a
// directory of tiles (the cloud in three files) gives the faces of the one file.
TEST(Slabs, TasksDependOnThePlanAlone) {
  const Sample s = torus(30000, 4, 1.0, 0.4, Sampling::Random);
  const fs::path in = scratch("order.ply");
  ASSERT_TRUE(writeBinaryPLY(in, s.points));
  const SlabRun a = runTasks({in}, 6000);
  const SlabRun b = runTasks({in}, 6000, true);
  EXPECT_EQ(a.tris, b.tris);
  std::vector<std::string> parts;
  for (int f = 0; f < 3; ++f) {
    const std::size_t lo = s.points.size() * f / 3, hi = s.points.size() * (f + 1) / 3;
    parts.push_back(scratch("part" + std::to_string(f) + ".ply"));
    ASSERT_TRUE(writeBinaryPLY(parts.back(), Points(s.points.begin() + lo, s.points.begin() + hi)));
  }
  const SlabRun c = runTasks(parts, 6000);
  EXPECT_EQ(a.tris, c.tris);
}

// Cuts too close for the bands about them are merged, with a warning; a cloud of one slab's
// size is one slab with no seam.
TEST(Slabs, ThinSlabsAreMerged) {
  const Sample s = sphere(4000, 2);
  const fs::path in = scratch("thin.ply");
  ASSERT_TRUE(writeBinaryPLY(in, s.points));
  SlabPlan plan;
  ASSERT_EQ(pcl_ipd_cli::planSlabs({in.string()}, 100, plan), "");
  EXPECT_LT(plan.slabs(), 40);
  EXPECT_FALSE(plan.warnings.empty());
  const SlabRun run = runTasks({in}, 100);
  EXPECT_TRUE(checkMesh(s.points, run.tris).isCleanManifold());
  ASSERT_EQ(pcl_ipd_cli::planSlabs({in.string()}, 10000, plan), "");
  EXPECT_EQ(plan.slabs(), 1);
}

TEST(Slabs, BadInputIsAnError) {
  SlabPlan plan;
  EXPECT_NE(pcl_ipd_cli::planSlabs({scratch("missing.ply").string()}, 1000, plan), "");
  EXPECT_NE(pcl_ipd_cli::planSlabs({}, 1000, plan), "");
  const fs::path ascii = fs::path(PCL_IPD_DEMO_DATA_DIR) / "bun_zipper.ply";
  EXPECT_NE(pcl_ipd_cli::planSlabs({ascii.string()}, 1000, plan).find("binary"), std::string::npos);
  const fs::path few = scratch("few.ply");
  ASSERT_TRUE(writeBinaryPLY(few, {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)}));
  EXPECT_NE(pcl_ipd_cli::planSlabs({few.string()}, 1000, plan).find("three"), std::string::npos);
  // A file that changed after it was planned.
  const Sample s = sphere(20000, 1);
  const fs::path in = scratch("changed.ply");
  ASSERT_TRUE(writeBinaryPLY(in, s.points));
  ASSERT_EQ(pcl_ipd_cli::planSlabs({in.string()}, 5000, plan), "");
  ASSERT_TRUE(writeBinaryPLY(in, Points(s.points.begin(), s.points.begin() + 10000)));
  pcl_ipd_cli::SlabMesh slab;
  EXPECT_NE(pcl_ipd_cli::meshSlab(plan, 0, {}, {}, slab).find("changed"), std::string::npos);
  EXPECT_NE(pcl_ipd_cli::meshSlab(plan, plan.slabs(), {}, {}, slab), "");
}

} // namespace
} // namespace pcl_ipd_test
