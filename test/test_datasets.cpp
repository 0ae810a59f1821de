// Real data: meshes whose vertices serve as the cloud (their faces as ground truth), the
// Stanford bunny scan, and PCL's own test clouds. Figures are printed for the issue notes.
#include "run_ipd.h"

#include <support/mesh_checker.h>
#include <support/mesh_io.h>
#include <support/shapes.h>

#include <gtest/gtest.h>

#ifdef _OPENMP
#include <omp.h>
#endif
#include <pcl/io/pcd_io.h>

#include <cstdio>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace pcl_ipd_test {
namespace {

const std::string kData = PCL_IPD_TEST_DATA_DIR;
const std::string kDemo = PCL_IPD_DEMO_DATA_DIR;

void print(const std::string& label, std::size_t points, const MeshReport& m) {
  std::printf("[figures] %-20s points %6zu tris %6zu used %6zu comps %4zu loops %4zu chi %5ld "
              "clean %d below10 %.2f%%\n",
              label.c_str(), points, m.triangles, m.vertices_used, m.components, m.boundary_loops,
              m.euler_characteristic, m.isCleanManifold() ? 1 : 0, 100 * m.share_below_10deg);
}

MeshReport run(const std::string& label, const Points& pts, IpdRun* out = nullptr) {
  auto cloud = toCloud(pts);
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  const IpdRun r = reconstruct<pcl::PointXYZ>(cloud, ipd);
  const MeshReport m = checkMesh(toPoints(*cloud), r.triangles);
  print(label, pts.size(), m);
  if (out) *out = r;
  return m;
}

long genusOf(const MeshReport& m) {
  return (2 * static_cast<long>(m.components) - m.euler_characteristic -
          static_cast<long>(m.boundary_loops)) /
         2;
}

struct GroundTruth {
  std::string file;
  int genus;
  std::size_t loops;
};

void PrintTo(const GroundTruth& g, std::ostream* os) {
  *os << g.file;
}

class ClosedMeshes : public ::testing::TestWithParam<GroundTruth> {};

TEST_P(ClosedMeshes, VerticesGiveTheSurfaceBack) {
  Points pts;
  Triangles truth;
  ASSERT_TRUE(readOFF(kData + "/" + GetParam().file, pts, truth));
  const MeshReport gt = checkMesh(pts, truth, false);
  ASSERT_EQ(gt.boundary_loops, GetParam().loops);
  const MeshReport m = run(GetParam().file, pts);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  // Decimated meshes are far from uniform samples (long thin triangles in flat parts): the
  // stated tolerances are one hole per hundred vertices and 98.5 % of the vertices used
  // (camelhead: 98.6 %).
  EXPECT_EQ(m.components, 1u) << m.summary();
  // No spurious handle, no lost tunnel: the genus of the truth exactly. Stated exception:
  // camelhead (a decimated scan with 5 self-intersecting face pairs, very uneven vertices)
  // keeps spurious handles, measured genus 6 (it was 11; CGAL: 6).
  if (GetParam().file == "camelhead.off") {
    EXPECT_LE(genusOf(m), 8) << m.summary();
  } else {
    EXPECT_EQ(genusOf(m), GetParam().genus) << m.summary();
  }
  EXPECT_LE(m.boundary_loops, GetParam().loops + pts.size() / 100) << m.summary();
  EXPECT_GT(m.vertices_used, pts.size() * 985 / 1000) << m.summary();
}

INSTANTIATE_TEST_SUITE_P(Libigl, ClosedMeshes,
                         ::testing::Values(GroundTruth{"bunny.off", 0, 0},
                                           GroundTruth{"3holes.off", 3, 0},
                                           GroundTruth{"fertility.off", 4, 0},
                                           GroundTruth{"fandisk.off", 0, 0},
                                           GroundTruth{"camelhead.off", 0, 1}),
                         [](const auto& info) {
                           std::string s = info.param.file;
                           return s.substr(0, s.find('.'));
                         });

TEST(Datasets, FullStanfordBunny) {
  Points pts;
  Triangles truth;
  ASSERT_TRUE(readPLY(kDemo + "/bun_zipper.ply", pts, truth));
  ASSERT_EQ(pts.size(), 35947u);
  const MeshReport m = run("bun_zipper.ply", pts);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_EQ(m.components, 1u) << m.summary();
  // The scan has 5 real holes at the bottom; a few small ones may remain in doubly scanned
  // areas, but no spurious handle: genus 0.
  EXPECT_LE(m.boundary_loops, 8u) << m.summary();
  EXPECT_EQ(m.euler_characteristic, 2 - static_cast<long>(m.boundary_loops)) << m.summary();
  EXPECT_GT(m.vertices_used, pts.size() * 995 / 1000) << m.summary();
}

TEST(Datasets, DecimatedBunnies) {
  for (const char* f : {"bun_zipper_res3.ply", "bun_zipper_res4.ply"}) {
    Points pts;
    Triangles truth;
    ASSERT_TRUE(readPLY(kData + "/" + f, pts, truth));
    const MeshReport m = run(f, pts);
    EXPECT_TRUE(m.isCleanManifold()) << f << ": " << m.summary();
    EXPECT_GT(m.vertices_used, pts.size() * 95 / 100) << f << ": " << m.summary();
  }
}

TEST(Datasets, PclTestCloudsWithAndWithoutNormals) {
  pcl::PointCloud<pcl::PointNormal>::Ptr bun0(new pcl::PointCloud<pcl::PointNormal>);
  ASSERT_EQ(pcl::io::loadPCDFile(kData + "/bun0.pcd", *bun0), 0);
  pcl::ImprovedIPD<pcl::PointNormal> ipd;
  const IpdRun r = reconstruct<pcl::PointNormal>(bun0, ipd);
  const MeshReport m = checkMesh(toPoints(*bun0), r.triangles);
  print("bun0.pcd", bun0->size(), m);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_GT(m.vertices_used, bun0->size() * 9 / 10);

  for (const char* f : {"bunny.pcd", "milk.pcd"}) {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    ASSERT_EQ(pcl::io::loadPCDFile(kData + "/" + f, cloud), 0) << f;
    const MeshReport mm = run(f, toPoints(cloud));
    EXPECT_TRUE(mm.isCleanManifold()) << f << ": " << mm.summary();
    EXPECT_GT(mm.vertices_used, cloud.size() * 9 / 10) << f;
    if (std::string(f) == "milk.pcd") {
      // A partial scan whose notched border the front used to zip shut: genus 112 before the
      // tunnel rules, measured 1 now (CGAL: 2); 16 loops (CGAL: 20).
      EXPECT_LE(genusOf(mm), 3) << mm.summary();
      EXPECT_LE(mm.boundary_loops, 20u) << mm.summary();
    }
  }
}

// Real scans have no ground truth here, so these are regression bounds, each stated with what
// we measured and what CGAL's advancing front makes of the same file (docs/benchmarks.md).
TEST(Datasets, LidarSweeps) {
  // Measured: 113 / 111 components, 285 / 273 loops, genus 8 / 21 (CGAL: 51 / 50, 409 / 439,
  // 96 / 85). Before the ring-balanced neighbour lists: 1,231 components.
  for (const char* f : {"lidar_sweep.pcd", "lidar_sweep2.pcd"}) {
    pcl::PointCloud<pcl::PointXYZI> cloud;
    ASSERT_EQ(pcl::io::loadPCDFile(kDemo + "/" + f, cloud), 0);
    const MeshReport m = run(f, toPoints(cloud));
    EXPECT_TRUE(m.isCleanManifold()) << f << ": " << m.summary();
    EXPECT_GT(m.triangles, cloud.size() * 3 / 2) << f;
    EXPECT_LE(m.components, 150u) << f << ": " << m.summary();
    EXPECT_LE(m.boundary_loops, 350u) << f << ": " << m.summary();
    EXPECT_LE(genusOf(m), 30) << f << ": " << m.summary();
  }
}

// Seen from their sensor (the files' VIEWPOINT, the origin), the sweeps' meshes have no back
// face: before the rule (docs/algorithm.md §4 rule 10), 11.2 % and 17.4 % of their triangles
// faced away beyond it, pleats over noisy walls, and seeds across scan lines
// made components of one or two triangles. Measured: 0 back faces, 70 / 68 components, 239 /
// 210 loops, 95.3 / 94.6 % of the points used (without the sensor: 66 / 87, 247 / 221).
TEST(Datasets, LidarSweepsSeenFromTheirSensor) {
  for (const char* f : {"lidar_sweep.pcd", "lidar_sweep2.pcd"}) {
    pcl::PointCloud<pcl::PointXYZI>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZI>);
    ASSERT_EQ(pcl::io::loadPCDFile(kDemo + "/" + f, *cloud), 0);
    pcl::ImprovedIPD<pcl::PointXYZI> ipd;
    ipd.setUseSensorOrigin(true);
    const IpdRun r = reconstruct<pcl::PointXYZI>(cloud, ipd);
    const Points pts = toPoints(*cloud);
    const MeshReport m = checkMesh(pts, r.triangles);
    print(std::string(f) + " sensor", pts.size(), m);
    EXPECT_TRUE(m.isCleanManifold()) << f << ": " << m.summary();
    const Eigen::Vector3d sensor = cloud->sensor_origin_.head<3>().cast<double>();
    std::size_t back = 0;
    for (const auto& t : r.triangles) {
      const Eigen::Vector3d at = (pts[t[0]] + pts[t[1]] + pts[t[2]]) / 3.0;
      const Eigen::Vector3d n = (pts[t[1]] - pts[t[0]]).cross(pts[t[2]] - pts[t[0]]).normalized();
      back += n.dot((sensor - at).normalized()) < -0.3;
    }
    EXPECT_EQ(back, 0u) << f;
    EXPECT_LE(m.components, 80u) << f << ": " << m.summary();
    EXPECT_LE(m.boundary_loops, 260u) << f << ": " << m.summary();
    EXPECT_GT(m.vertices_used, pts.size() * 85 / 100) << f << ": " << m.summary();
  }
}

// The guarantees on the inputs that exercise the newer rules (gap rims, lists rebuilt along
// lines, tunnels, pleats): the same mesh again, the same with one thread, and a cancelled run
// that still leaves a clean mesh.
TEST(Datasets, DeterministicOnOneOrManyThreadsAndCancellableOnScans) {
  pcl::PointCloud<pcl::PointXYZI> lidar;
  ASSERT_EQ(pcl::io::loadPCDFile(kDemo + "/lidar_sweep.pcd", lidar), 0);
  const std::vector<std::pair<std::string, Points>> inputs = {
      {"lidar_sweep.pcd", toPoints(lidar)},
      {"random sphere", sphere(20000, 3, 1.0, Eigen::Vector3d::Zero(), Sampling::Random).points},
      {"scan-line torus", torus(12000, 4, 1.0, 0.4, Sampling::ScanLines).points}};
  for (const auto& [name, pts] : inputs) {
    const IpdRun first = reconstruct(pts), again = reconstruct(pts);
    EXPECT_EQ(first.triangles, again.triangles) << name;
#ifdef _OPENMP
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    const IpdRun single = reconstruct(pts);
    omp_set_num_threads(threads);
    EXPECT_EQ(first.triangles, single.triangles) << name << ": one thread";
#endif
    pcl::ImprovedIPD<pcl::PointXYZ> ipd;
    const std::size_t half = first.triangles.size() / 2;
    ipd.setProgressCallback([half](const pcl_ipd::Progress& p) {
      return !(std::string(p.stage) == "growth" && p.triangles > half);
    });
    const IpdRun cut = reconstruct<pcl::PointXYZ>(toCloud(pts), ipd);
    EXPECT_TRUE(ipd.wasCancelled()) << name;
    EXPECT_LT(cut.triangles.size(), first.triangles.size()) << name;
    const MeshReport m = checkMesh(toPoints(*toCloud(pts)), cut.triangles);
    EXPECT_TRUE(m.isCleanManifold()) << name << ": " << m.summary();
  }
}

TEST(Datasets, RawRangeScan) {
  // Measured: 4 components, 13 loops, genus 0 (CGAL: 1, 11, 1).
  Points pts;
  Triangles none;
  ASSERT_TRUE(readPLY(kDemo + "/bun045.ply", pts, none));
  const MeshReport m = run("bun045.ply", pts);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_LE(m.components, 6u) << m.summary();
  EXPECT_LE(m.boundary_loops, 18u) << m.summary();
  EXPECT_EQ(genusOf(m), 0) << m.summary();
  EXPECT_GT(m.vertices_used, pts.size() * 99 / 100) << m.summary();
}

} // namespace
} // namespace pcl_ipd_test
