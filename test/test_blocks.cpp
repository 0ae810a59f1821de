// Partitioned growth (docs/algorithm.md §8): the mesh does not depend on the thread count, the
// seams between blocks leave no trace in the topology, and cancel, observers and every
// guarantee work as in a single block.
#include "run_ipd.h"

#include <pcl_ipd/engine/reconstruct.h>

#include "engine/blocks.h"
#include <support/mesh_checker.h>
#include <support/rng.h>
#include <support/shapes.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <set>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_ipd_test {
namespace {

pcl_ipd::Parameters blocksOf(int points) {
  pcl_ipd::Parameters p;
  p.block_points = points;
  return p;
}

struct Case {
  std::string name;
  Sampling sampling;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name << " " << samplingName(c.sampling);
}

std::string caseName(const ::testing::TestParamInfo<Case>& info) {
  return info.param.name + "_" + samplingName(info.param.sampling);
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const char* name :
       {"sphere", "torus", "genus2", "planeWithHole", "twoSpheres", "thinSlab", "nonUniformSphere"})
    for (const Sampling s : {Sampling::BlueNoise, Sampling::Random}) out.push_back({name, s});
  for (const Sampling s : {Sampling::BlueNoise, Sampling::Random}) out.push_back({"cube", s});
  return out;
}

class Blocks : public ::testing::TestWithParam<Case> {};

// Eight blocks against one: components, handles and holes within 1 % (+1) of the single
// block's, every guarantee kept.
TEST_P(Blocks, SeamsLeaveNoTraceInTheTopology) {
  const Case& c = GetParam();
  Sample s;
  for (const auto& [shape, make] : allSamplers(c.sampling))
    if (shape == c.name) s = make(40000, 11);
  ASSERT_FALSE(s.points.empty());
  const pcl_ipd::Result one = pcl_ipd::reconstructPoints(s.points, {}, blocksOf(0));
  const pcl_ipd::Result eight = pcl_ipd::reconstructPoints(s.points, {}, blocksOf(5000));
  ASSERT_TRUE(one.ok) << one.message;
  ASSERT_TRUE(eight.ok) << eight.message;
  EXPECT_EQ(one.blocks, 1);
  EXPECT_EQ(eight.blocks, 8);
  const MeshReport a = checkMesh(s.points, one.triangles, false);
  const MeshReport b = checkMesh(s.points, eight.triangles);
  EXPECT_TRUE(b.isCleanManifold()) << b.summary();
  // Stated tolerance on the cube: one hole and 0.1 % of the points more. Its creases keep
  // triangle-sized holes and unused points that move with the order of growth (measured: 2 and
  // 4 such holes in one and eight blocks of the random cube, none along a block border; 45 of
  // 40,000 points more left out in eight blocks of the blue-noise one). So does the rim of the
  // random plate, 2 spacings in radius: three holes more (measured on seeds 11-17: 8-17 loops in
  // one block, -2 to +3 in eight).
  const bool creased = c.name == "cube";
  const bool rim = c.name == "thinSlab" && c.sampling == Sampling::Random;
  const auto within = [creased, rim](std::size_t blocks, std::size_t single) {
    return blocks <= single + single / 100 + (rim ? 3 : (creased ? 2 : 1));
  };
  EXPECT_TRUE(within(b.components, a.components)) << b.summary() << "\none block: " << a.summary();
  EXPECT_TRUE(within(b.boundary_loops, a.boundary_loops))
      << b.summary() << "\none block: " << a.summary();
  EXPECT_TRUE(within(static_cast<std::size_t>(b.genus()), static_cast<std::size_t>(a.genus())))
      << b.summary() << "\none block: " << a.summary();
  EXPECT_GE(b.vertices_used + b.vertices_used / (creased ? 500 : 1000) + 2, a.vertices_used);
  // Blocks facing the wrong way would still be a clean manifold: they must face out as one
  // block does (where a piece of the shape has no outside, as on a plane, both sides count).
  if (s.closed) {
    EXPECT_GE(outwardFraction(s.points, eight.triangles, s.outward),
              outwardFraction(s.points, one.triangles, s.outward) - 0.01);
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, Blocks, ::testing::ValuesIn(cases()), caseName);

// Where two sheets lie a few spacings apart (a thin plate's faces), every point has a second
// sheet near it, and the seams between blocks must still decide how the blocks face. The first
// four samples are ones where, before, no vote crossed a seam and a block whose own seed faced
// in stayed so (1 of 8 blocks, 12 % of the triangles turned over; 99.9 % outward in one block).
// In the last, one block's growth stepped to the plate's other face, and its piece held the
// highest point: when that piece set the way of all, 9 % came out outward; now the way most
// triangles face wins (measured 91 %; 92 % in one block).
TEST(Blocks, ThinSheetsFaceOutAcrossSeams) {
  struct Sampled {
    double noise;
    std::uint64_t seed;
    double outward;
  };
  const Sampled cases[] = {
      {0.1, 5, 0.99}, {0.1, 7, 0.99}, {0.2, 2, 0.99}, {0.2, 3, 0.99}, {0.3, 6, 0.85}};
  for (const auto& [noise, seed, outward] : cases) {
    Sample s = thinSlab(40000, seed, Sampling::Random);
    addNoise(s, noise, seed + 100);
    const pcl_ipd::Result eight = pcl_ipd::reconstructPoints(s.points, {}, blocksOf(5000));
    ASSERT_TRUE(eight.ok) << eight.message;
    EXPECT_EQ(eight.blocks, 8);
    const MeshReport r = checkMesh(s.points, eight.triangles);
    EXPECT_TRUE(r.isCleanManifold()) << r.summary();
    EXPECT_GT(outwardFraction(s.points, eight.triangles, s.outward), outward)
        << "noise " << noise << " seed " << seed;
  }
}

// The blocks depend on the points alone: one thread or two, the same mesh, bit for bit.
TEST(Blocks, SameMeshOnOneOrTwoThreads) {
#ifndef _OPENMP
  GTEST_SKIP() << "built without OpenMP: one thread only";
#else
  const int threads = omp_get_max_threads();
  for (const auto& s : {sphere(30000, 2, 1.0, Eigen::Vector3d::Zero(), Sampling::Random),
                        cube(30000, 3, 1.0, Sampling::Random)}) {
    omp_set_num_threads(1);
    const pcl_ipd::Result single = pcl_ipd::reconstructPoints(s.points, {}, blocksOf(4000));
    omp_set_num_threads(2);
    const pcl_ipd::Result two = pcl_ipd::reconstructPoints(s.points, {}, blocksOf(4000));
    omp_set_num_threads(threads);
    ASSERT_TRUE(single.ok) << single.message;
    EXPECT_GT(single.blocks, 1);
    EXPECT_EQ(single.triangles, two.triangles);
    EXPECT_EQ(single.states, two.states);
    EXPECT_EQ(single.boundary_loops, two.boundary_loops);
  }
#endif
}

// A cancel while the blocks grow stops them all, and leaves a consistent partial mesh.
TEST(Blocks, CancelStopsEveryBlock) {
  const Sample s = sphere(40000, 4);
  const std::size_t quarter = s.points.size() / 2; // of about 2n triangles
  pcl_ipd::EngineCallbacks cb;
  bool growth_seen = false;
  cb.progress = [&](const pcl_ipd::Progress& p) {
    growth_seen = growth_seen || std::string(p.stage) == "growth";
    return !(std::string(p.stage) == "growth" && p.triangles > quarter);
  };
  const pcl_ipd::Result r = pcl_ipd::reconstructPoints(s.points, {}, blocksOf(5000), cb);
  EXPECT_TRUE(growth_seen);
  EXPECT_TRUE(r.cancelled);
  EXPECT_LT(r.triangles.size(), s.points.size());
  EXPECT_TRUE(checkMesh(s.points, r.triangles).isCleanManifold());
}

// With an observer the blocks grow in turn on the calling thread, and triangle() minus
// removed() events replay the final mesh, as in one block.
TEST(Blocks, ObserverEventsReplayTheMesh) {
  struct Replay : pcl_ipd::GrowthObserver {
    std::multiset<std::array<int, 3>> mesh;
    void triangle(const std::array<int, 3>& t, int, int) override { mesh.insert(t); }
    void removed(const std::array<int, 3>& t) override {
      const auto it = mesh.find(t);
      ASSERT_NE(it, mesh.end());
      mesh.erase(it);
    }
  } replay;
  const Sample s = torus(20000, 5, 1.0, 0.4, Sampling::Random);
  pcl_ipd::EngineCallbacks cb;
  cb.observer = &replay;
  const pcl_ipd::Result r = pcl_ipd::reconstructPoints(s.points, {}, blocksOf(4000), cb);
  ASSERT_TRUE(r.ok);
  EXPECT_GT(r.blocks, 1);
  const std::multiset<std::array<int, 3>> final_mesh(r.triangles.begin(), r.triangles.end());
  EXPECT_EQ(replay.mesh, final_mesh);
  // And the mesh is the one grown without an observer.
  EXPECT_EQ(pcl_ipd::reconstructPoints(s.points, {}, blocksOf(4000)).triangles, r.triangles);
}

// Far outliers (whose triangles span many cells of the seam test, or none) and blocks left
// with few core points change nothing of the guarantees.
TEST(Blocks, OutliersAndSmallBlocksKeepTheGuarantees) {
  Sample s = sphere(30000, 7, 1.0, Eigen::Vector3d::Zero(), Sampling::Random);
  addOutliers(s, 0.01, 8);
  Points far = s.points;
  for (int i = 0; i < 40; ++i) far.push_back(Eigen::Vector3d(1e6 + i, -1e6, 1e5 * i));
  for (const Points* pts : {&s.points, &far}) {
    const pcl_ipd::Result r = pcl_ipd::reconstructPoints(*pts, {}, blocksOf(1000));
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_GT(r.blocks, 20);
    const MeshReport m = checkMesh(*pts, r.triangles);
    EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  }
}

// Dropping triangles leaves every vertex on one fan: a drop that would leave a bowtie takes
// the smaller side too.
TEST(Blocks, DroppingTrianglesKeepsVerticesOnOneFan) {
  // A fan of six triangles round vertex 0; dropping triangles 1 and 4 leaves two fans at 0.
  pcl_ipd::detail::BlockMeshes mesh;
  for (int t = 0; t < 6; ++t) mesh.triangles.push_back({0, 1 + t, 1 + (t + 1) % 6});
  // Beyond edge 2-3: once the side with 3 goes, this meets the rest at vertex 2 alone.
  mesh.triangles.push_back({2, 8, 3});
  mesh.contested.assign(mesh.triangles.size(), 0);
  pcl_ipd::detail::dropTriangles(mesh, {1, 4}, 9, nullptr);
  Points pts(9, Eigen::Vector3d::Zero());
  for (int v = 1; v <= 6; ++v)
    pts[v] = Eigen::Vector3d(std::cos(v * M_PI / 3), std::sin(v * M_PI / 3), 0);
  pts[8] = Eigen::Vector3d(0.9, 1.6, 0);
  const MeshReport m = checkMesh(pts, mesh.triangles, false);
  EXPECT_EQ(m.non_manifold_vertices, 0u) << m.summary();
  EXPECT_EQ(mesh.triangles.size(), 2u); // the two triangles of one side are all that is left
  EXPECT_EQ(mesh.contested.size(), mesh.triangles.size());
}

TEST(Blocks, BlockSizeIsValidated) {
  EXPECT_TRUE(pcl_ipd::validateParameters(blocksOf(0)).empty());
  EXPECT_TRUE(pcl_ipd::validateParameters(blocksOf(pcl_ipd::kMinBlockPoints)).empty());
  EXPECT_NE(pcl_ipd::validateParameters(blocksOf(10)).find("block size"), std::string::npos);
  EXPECT_NE(pcl_ipd::validateParameters(blocksOf(-1)).find("block size"), std::string::npos);
  // A cloud smaller than two blocks is one block.
  const Sample s = sphere(3000, 6);
  EXPECT_EQ(pcl_ipd::reconstructPoints(s.points, {}, blocksOf(2000)).blocks, 1);
}

} // namespace
} // namespace pcl_ipd_test

namespace pcl_ipd_test {
namespace {

// Parameters::outward_centre reaches every block: seeds on a vertical wall, which neither up
// nor a mesh nearby orients, face away from it in every block, so the whole wall does.
TEST(Blocks, OutwardCentreOrientsEveryBlock) {
  Rng rng(7);
  Points wall;
  for (int i = 0; i < 20000; ++i) wall.emplace_back(0.0, rng.uniform(0, 2), rng.uniform(0, 1));
  for (const double side : {1.0, -1.0}) {
    pcl_ipd::Parameters p = blocksOf(2000);
    p.use_outward_centre = true;
    p.outward_centre = Eigen::Vector3d(side * 5, 1, 0.5);
    const pcl_ipd::Result r = pcl_ipd::reconstructPoints(wall, {}, p);
    ASSERT_GT(r.blocks, 4);
    ASSERT_GT(r.triangles.size(), 30000u);
    for (const auto& t : r.triangles) {
      const Eigen::Vector3d n = (wall[t[1]] - wall[t[0]]).cross(wall[t[2]] - wall[t[0]]);
      ASSERT_LT(side * n.x(), 0) << "a triangle faces the centre";
    }
  }
}

} // namespace
} // namespace pcl_ipd_test
