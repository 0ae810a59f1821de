// The PCL face of the library: point types, both reconstruct() overloads, outputs beside the
// mesh, the user's search object, progress and cancellation, observers, determinism.
#include "run_ipd.h"

#include <support/mesh_checker.h>
#include <support/shapes.h>

#include <gtest/gtest.h>

#include <pcl/common/io.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

namespace pcl_ipd_test {

// Defined in test_header_only.cpp, compiled with PCL_NO_PRECOMPILE for a custom point type.
MeshReport reconstructCustomPointType(const Sample& s);

namespace {

using pcl_ipd::PointState;

template <typename PointT> typename pcl::PointCloud<PointT>::Ptr cloudOf(const Sample& s) {
  typename pcl::PointCloud<PointT>::Ptr c(new pcl::PointCloud<PointT>);
  for (const auto& p : s.points) {
    PointT q;
    q.x = static_cast<float>(p.x());
    q.y = static_cast<float>(p.y());
    q.z = static_cast<float>(p.z());
    c->push_back(q);
  }
  return c;
}

template <typename PointT> class PointTypes : public ::testing::Test {};
using Instantiated = ::testing::Types<pcl::PointXYZ, pcl::PointXYZI, pcl::PointXYZRGB,
                                      pcl::PointXYZRGBA, pcl::PointNormal, pcl::PointXYZRGBNormal,
                                      pcl::PointXYZINormal, pcl::PointXYZLNormal>;
TYPED_TEST_SUITE(PointTypes, Instantiated);

// Normals stay zero here: the library must not need them.
TYPED_TEST(PointTypes, ClosedSphereWithoutNormals) {
  const Sample s = sphere(1500, 3);
  auto cloud = cloudOf<TypeParam>(s);
  pcl::ImprovedIPD<TypeParam> ipd;
  const IpdRun r = reconstruct<TypeParam>(cloud, ipd);
  const MeshReport m = checkMesh(toPoints(*cloud), r.triangles);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_EQ(m.boundary_edges, 0u) << m.summary();
  EXPECT_EQ(m.euler_characteristic, 2);
  EXPECT_GT(outwardFraction(toPoints(*cloud), r.triangles, s.outward), 0.999);
}

TEST(Api, ClassNameParametersAndDefaults) {
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  EXPECT_EQ(ipd.getKNearest(), 30);
  EXPECT_DOUBLE_EQ(ipd.getTheta(), M_PI / 4);
  EXPECT_EQ(ipd.getEnergyMode(), pcl_ipd::EnergyMode::Literal);
  ipd.setKNearest(25);
  ipd.setTheta(0.5);
  ipd.setMaximumHoleEdges(0);
  EXPECT_EQ(ipd.getParameters().k_nearest, 25);
  EXPECT_DOUBLE_EQ(ipd.getParameters().theta, 0.5);
  EXPECT_EQ(ipd.getMaximumHoleEdges(), 0);
}

TEST(Api, PolygonMeshKeepsTheInputCloudAndAgreesWithTheVerticesOverload) {
  const Sample s = sphere(1200, 5);
  auto cloud = cloudOf<pcl::PointXYZRGB>(s);
  for (auto& p : *cloud) p.r = 200;
  pcl::ImprovedIPD<pcl::PointXYZRGB> ipd;
  ipd.setInputCloud(cloud);
  pcl::PolygonMesh mesh;
  ipd.reconstruct(mesh);
  std::vector<pcl::Vertices> polygons;
  ipd.reconstruct(polygons);
  EXPECT_EQ(mesh.cloud.width * mesh.cloud.height, cloud->size());
  EXPECT_NE(pcl::getFieldIndex(mesh.cloud, "rgb"), -1);
  ASSERT_EQ(mesh.polygons.size(), polygons.size());
  for (std::size_t t = 0; t < polygons.size(); ++t)
    EXPECT_EQ(mesh.polygons[t].vertices, polygons[t].vertices);
}

TEST(Api, DeterministicAndUsesTheGivenSearchObject) {
  const Sample s = torus(3000, 11);
  auto cloud = toCloud(s.points);
  pcl::ImprovedIPD<pcl::PointXYZ> a, b;
  const IpdRun ra = reconstruct<pcl::PointXYZ>(cloud, a);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  b.setSearchMethod(tree);
  const IpdRun rb = reconstruct<pcl::PointXYZ>(cloud, b);
  EXPECT_EQ(tree->getInputCloud(), cloud);
  EXPECT_EQ(ra.triangles, rb.triangles);
  const IpdRun rc = reconstruct<pcl::PointXYZ>(cloud, b); // the same object again
  EXPECT_EQ(ra.triangles, rc.triangles);
}

TEST(Api, StatesPartsAndLoopsDescribeTheMesh) {
  const Sample s = planeWithHole(2500, 2);
  auto cloud = toCloud(s.points);
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  const IpdRun r = reconstruct<pcl::PointXYZ>(cloud, ipd);
  const MeshReport m = checkMesh(s.points, r.triangles);
  ASSERT_TRUE(m.isCleanManifold()) << m.summary();
  std::set<int> used;
  for (const auto& t : r.triangles) used.insert(t.begin(), t.end());
  ASSERT_EQ(r.states.size(), cloud->size());
  ASSERT_EQ(r.parts.size(), cloud->size());
  for (int p = 0; p < static_cast<int>(cloud->size()); ++p) {
    const PointState st = r.states[p];
    EXPECT_EQ(used.count(p) == 1, st == PointState::Fixed || st == PointState::Boundary) << p;
    EXPECT_EQ(used.count(p) == 1, r.parts[p] >= 0) << p;
  }
  EXPECT_EQ(r.loops.size(), m.boundary_loops);
  EXPECT_EQ(ipd.getNumberOfComponents(), static_cast<int>(m.components));
  std::size_t loop_vertices = 0;
  for (const auto& loop : r.loops) {
    loop_vertices += loop.size();
    for (auto v : loop) EXPECT_EQ(r.states[v], PointState::Boundary);
  }
  EXPECT_EQ(loop_vertices, m.boundary_edges); // loops are simple: one edge per vertex
  EXPECT_EQ(m.boundary_loops, 2u) << m.summary();
}

TEST(Api, ProgressIsReportedAndCancelLeavesAConsistentPartialMesh) {
  const Sample s = sphere(20000, 7);
  auto cloud = toCloud(s.points);
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  std::set<std::string> stages;
  std::size_t calls = 0;
  ipd.setProgressCallback([&](const pcl_ipd::Progress& p) {
    stages.insert(p.stage);
    ++calls;
    EXPECT_LE(p.done, p.total);
    return !(std::string(p.stage) == "growth" && p.triangles > 5000);
  });
  const IpdRun r = reconstruct<pcl::PointXYZ>(cloud, ipd);
  EXPECT_TRUE(ipd.wasCancelled());
  EXPECT_TRUE(stages.count("neighbours") && stages.count("growth"));
  EXPECT_GT(r.triangles.size(), 5000u);
  EXPECT_LT(r.triangles.size(), 39000u);
  const MeshReport m = checkMesh(s.points, r.triangles);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  bool front = false;
  for (const PointState st : r.states) front = front || st == PointState::Front;
  EXPECT_TRUE(front);

  EXPECT_TRUE(stages.count("preparation"));

  // Cancelling before growth gives no triangles at all, at whichever stage it comes.
  ipd.setProgressCallback([](const pcl_ipd::Progress&) { return false; });
  const IpdRun none = reconstruct<pcl::PointXYZ>(cloud, ipd);
  EXPECT_TRUE(ipd.wasCancelled());
  EXPECT_TRUE(none.triangles.empty());
  for (const std::size_t pass : {0, 1, 2, 3, 4}) {
    ipd.setProgressCallback([pass](const pcl_ipd::Progress& p) {
      return !(std::string(p.stage) == "preparation" && p.done == pass);
    });
    const IpdRun in_preparation = reconstruct<pcl::PointXYZ>(cloud, ipd);
    EXPECT_TRUE(ipd.wasCancelled()) << pass;
    EXPECT_TRUE(in_preparation.triangles.empty()) << pass;
    std::size_t free = 0;
    for (const PointState st : in_preparation.states) free += st == PointState::Free;
    EXPECT_EQ(free, s.points.size()) << pass; // every point usable, none used
  }
}

struct Recorder : pcl_ipd::GrowthObserver {
  std::size_t seeds = 0, triangles = 0, boundaries = 0, done = 0;
  std::set<int> vertices;
  void seed(int, const std::array<int, 3>&) override { ++seeds; }
  void triangle(const std::array<int, 3>& t, int, int) override {
    ++triangles;
    vertices.insert(t.begin(), t.end());
  }
  void boundary(int, int) override { ++boundaries; }
  std::size_t removed_count = 0;
  void removed(const std::array<int, 3>&) override { ++removed_count; }
  std::size_t edges = 0, chosen_in_ranked = 0, chosen_none = 0;
  void edge(int, int, const std::vector<int>& ranked, int chosen) override {
    ++edges;
    if (chosen == -1)
      ++chosen_none;
    else if (std::find(ranked.begin(), ranked.end(), chosen) != ranked.end())
      ++chosen_in_ranked;
  }
  void componentDone(int) override { ++done; }
};

// The observer is kept alive by the class as long as it holds it.
TEST(Api, ObserverLivesAsLongAsTheClassHoldsIt) {
  const Sample s = sphere(2000, 3);
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  std::weak_ptr<Recorder> watch;
  {
    const auto mine = std::make_shared<Recorder>();
    watch = mine;
    ipd.setGrowthObserver(mine);
  }
  const IpdRun r = reconstruct<pcl::PointXYZ>(toCloud(s.points), ipd);
  ASSERT_FALSE(watch.expired());
  EXPECT_EQ(watch.lock()->triangles - watch.lock()->removed_count, r.triangles.size());
  ipd.setGrowthObserver(nullptr);
  EXPECT_TRUE(watch.expired());
}

// getPointStates() speaks GP3's numbers, so GP3 code reads it right; getPointStateValues()
// gives the same states typed.
TEST(Api, PointStatesUseGP3Numbers) {
  using IPD = pcl::ImprovedIPD<pcl::PointXYZ>;
  using GP3 = pcl::GreedyProjectionTriangulation<pcl::PointNormal>;
  constexpr auto same = [](int ours, int theirs) { return ours == theirs; };
  static_assert(same(IPD::NONE, GP3::NONE) && same(IPD::FREE, GP3::FREE) &&
                    same(IPD::FRINGE, GP3::FRINGE) && same(IPD::BOUNDARY, GP3::BOUNDARY) &&
                    same(IPD::COMPLETED, GP3::COMPLETED),
                "GP3Type numbers");
  Sample s = planeWithHole(3000, 2);
  s.points.push_back(Eigen::Vector3d::Constant(NAN));
  IPD ipd;
  const IpdRun r = reconstruct<pcl::PointXYZ>(toCloud(s.points), ipd);
  const std::vector<int> gp3 = ipd.getPointStates();
  ASSERT_EQ(gp3.size(), s.points.size());
  std::set<int> seen;
  for (std::size_t p = 0; p < gp3.size(); ++p) {
    EXPECT_EQ(gp3[p], IPD::toGP3Type(r.states[p]));
    seen.insert(gp3[p]);
  }
  EXPECT_EQ(gp3.back(), GP3::NONE);
  EXPECT_TRUE(seen.count(GP3::COMPLETED) && seen.count(GP3::BOUNDARY)) << seen.size();
  EXPECT_EQ(IPD::toGP3Type(IPD::PointState::Front), GP3::FRINGE);
  EXPECT_EQ(IPD::toGP3Type(IPD::PointState::Free), GP3::FREE);
}

TEST(Api, ObserverSeesEveryTriangleInCloudIndices) {
  const Sample s = twoSpheres(3000, 4);
  auto cloud = toCloud(s.points);
  // Only every other point: the observer must still report indices into the full cloud.
  pcl::IndicesPtr subset(new pcl::Indices);
  for (int p = 0; p < static_cast<int>(cloud->size()); p += 2) subset->push_back(p);
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  const auto shared = std::make_shared<Recorder>();
  const Recorder& rec = *shared;
  ipd.setGrowthObserver(shared);
  ipd.setIndices(subset);
  const IpdRun r = reconstruct<pcl::PointXYZ>(cloud, ipd);
  EXPECT_EQ(rec.triangles - rec.removed_count, r.triangles.size());
  EXPECT_EQ(rec.seeds, static_cast<std::size_t>(ipd.getNumberOfComponents()));
  EXPECT_EQ(rec.done, rec.seeds);
  EXPECT_GT(rec.edges, r.triangles.size() / 2);
  EXPECT_EQ(rec.chosen_in_ranked + rec.chosen_none, rec.edges);
  EXPECT_EQ(rec.chosen_none, rec.boundaries);
  for (int v : rec.vertices) EXPECT_EQ(v % 2, 0);
}

TEST(Api, InputNormalsOrientTheSeed) {
  const Sample s = sphere(1500, 9);
  auto cloud = cloudOf<pcl::PointNormal>(s);
  for (auto& p : *cloud) p.getNormalVector3fMap() = -p.getVector3fMap(); // pointing inwards
  pcl::ImprovedIPD<pcl::PointNormal> ipd;
  IpdRun r = reconstruct<pcl::PointNormal>(cloud, ipd);
  EXPECT_LT(outwardFraction(s.points, r.triangles, s.outward), 0.001);
  ipd.setUseInputNormals(false);
  r = reconstruct<pcl::PointNormal>(cloud, ipd);
  EXPECT_GT(outwardFraction(s.points, r.triangles, s.outward), 0.999);
}

TEST(Api, HeaderOnlyUseWithACustomPointType) {
  const Sample s = sphere(1000, 1);
  const MeshReport m = reconstructCustomPointType(s);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_EQ(m.euler_characteristic, 2) << m.summary();
}

} // namespace
} // namespace pcl_ipd_test
