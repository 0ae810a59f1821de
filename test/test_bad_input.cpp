// Bad input never crashes or hangs: it gets an error or warning and an empty or partial mesh, and
// whatever triangles come out are still clean and index the input cloud.
#include "run_ipd.h"

#include <support/mesh_checker.h>
#include <support/shapes.h>

#include <gtest/gtest.h>
#include <pcl/common/io.h>

#include <cmath>
#include <limits>
#include <set>

namespace pcl_ipd_test {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

void expectClean(const Points& pts, const Triangles& tris) {
  const MeshReport m = checkMesh(pts, tris);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_EQ(m.out_of_range_indices, 0u);
}

TEST(BadInput, NoInputCloud) {
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  pcl::PolygonMesh mesh;
  ipd.reconstruct(mesh);
  EXPECT_TRUE(mesh.polygons.empty());
  std::vector<pcl::Vertices> polygons{pcl::Vertices()};
  ipd.reconstruct(polygons);
  EXPECT_TRUE(polygons.empty());
  EXPECT_FALSE(ipd.getRunSummary().message.empty());
}

TEST(BadInput, EmptyAndTinyClouds) {
  for (int n : {0, 1, 2}) {
    Cloud::Ptr cloud(new Cloud);
    for (int p = 0; p < n; ++p) cloud->push_back(pcl::PointXYZ(p, 0, 0));
    pcl::ImprovedIPD<pcl::PointXYZ> ipd;
    ipd.setInputCloud(cloud);
    pcl::PolygonMesh mesh;
    ipd.reconstruct(mesh);
    EXPECT_TRUE(mesh.polygons.empty()) << n;
    EXPECT_EQ(ipd.getPointStates().size(), static_cast<std::size_t>(n));
  }
}

TEST(BadInput, ThreePointsMakeOneTriangle) {
  const IpdRun r = reconstruct(Points{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  ASSERT_EQ(r.triangles.size(), 1u);
  expectClean({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, r.triangles);
}

TEST(BadInput, NonFinitePointsAreSkipped) {
  Sample s = sphere(1500, 1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::set<int> bad;
  for (int p = 0; p < static_cast<int>(s.points.size()); p += 37) {
    s.points[p] = p % 2 ? Eigen::Vector3d(nan, 0, 0) : Eigen::Vector3d(0, inf, -inf);
    bad.insert(p);
  }
  Cloud::Ptr cloud = toCloud(s.points);
  cloud->is_dense = true; // lying about it must not matter
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  const IpdRun r = reconstruct<pcl::PointXYZ>(cloud, ipd);
  ASSERT_FALSE(r.triangles.empty());
  for (const auto& t : r.triangles)
    for (int v : t) EXPECT_EQ(bad.count(v), 0u);
  for (int p : bad) EXPECT_EQ(r.states[p], static_cast<int>(pcl_ipd::PointState::None));
  Points finite = s.points;
  for (int p : bad) finite[p] = Eigen::Vector3d(1e3 + p, 0, 0); // keep indices, drop NaN
  expectClean(finite, r.triangles);
}

TEST(BadInput, AllPointsNonFinite) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const IpdRun r = reconstruct(Points(10, Eigen::Vector3d(nan, nan, nan)));
  EXPECT_TRUE(r.triangles.empty());
}

TEST(BadInput, ExactDuplicatesAreIgnored) {
  Sample s = sphere(1500, 2);
  Points pts = s.points;
  pts.insert(pts.end(), s.points.begin(), s.points.end()); // every point twice
  pts.insert(pts.end(), s.points.begin(), s.points.begin() + 100);
  const IpdRun r = reconstruct(pts);
  const MeshReport m = checkMesh(pts, r.triangles);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_EQ(m.boundary_edges, 0u) << m.summary();
  EXPECT_EQ(r.summary.duplicates, s.points.size() + 100);
  for (const auto& t : r.triangles)
    for (int v : t) EXPECT_LT(v, static_cast<int>(s.points.size())); // the first copy is kept
}

TEST(BadInput, AllPointsIdentical) {
  const IpdRun r = reconstruct(Points(50, Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(r.triangles.empty());
  EXPECT_FALSE(r.summary.message.empty());
}

TEST(BadInput, CollinearPoints) {
  Points pts;
  for (int p = 0; p < 200; ++p) pts.emplace_back(0.01 * p, 0.02 * p, -0.005 * p);
  const IpdRun r = reconstruct(pts);
  EXPECT_TRUE(r.triangles.empty());
  EXPECT_FALSE(r.summary.message.empty());
}

TEST(BadInput, CoplanarGridIsTriangulatedAsOneSheet) {
  Points pts;
  for (int x = 0; x < 40; ++x)
    for (int y = 0; y < 40; ++y) pts.emplace_back(x * 0.1, y * 0.1, 0.0);
  const IpdRun r = reconstruct(pts);
  const MeshReport m = checkMesh(pts, r.triangles);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_EQ(m.components, 1u);
  EXPECT_EQ(m.boundary_loops, 1u) << m.summary();
  EXPECT_EQ(m.vertices_used, pts.size());
  EXPECT_EQ(m.euler_characteristic, 1);
}

TEST(BadInput, FarFromTheOriginAndTinyScale) {
  const Sample s = sphere(2000, 3);
  for (const auto& [scale, offset] :
       {std::make_pair(1.0, 1e5), std::make_pair(1e-6, 0.0), std::make_pair(1e-6, 1e-4)}) {
    Points pts;
    for (const auto& p : s.points) pts.push_back(p * scale + Eigen::Vector3d::Constant(offset));
    Cloud::Ptr cloud = toCloud(pts);
    pcl::ImprovedIPD<pcl::PointXYZ> ipd;
    const IpdRun r = reconstruct<pcl::PointXYZ>(cloud, ipd);
    const MeshReport m = checkMesh(toPoints(*cloud), r.triangles);
    EXPECT_TRUE(m.isCleanManifold()) << scale << " " << offset << ": " << m.summary();
    // float storage quantises 1e5 to ~8e-3, close to this sphere's spacing: only ask for a mesh.
    if (offset < 1e4) {
      EXPECT_EQ(m.boundary_edges, 0u) << scale << " " << offset;
    }
    EXPECT_GT(m.vertices_used, pts.size() * 9 / 10) << scale << " " << offset;
  }
}

TEST(BadInput, KLargerThanTheCloud) {
  const Sample s = sphere(40, 4);
  pcl_ipd::Parameters p;
  p.k_nearest = 500;
  const IpdRun r = reconstruct(s.points, p);
  EXPECT_FALSE(r.triangles.empty());
  expectClean(s.points, r.triangles);
}

TEST(BadInput, InvalidParametersAreRejected) {
  const Sample s = sphere(500, 5);
  const auto bad = [&](auto&& tweak) {
    pcl_ipd::Parameters p;
    tweak(p);
    const IpdRun r = reconstruct(s.points, p);
    EXPECT_TRUE(r.triangles.empty());
    EXPECT_FALSE(r.summary.message.empty());
  };
  bad([](pcl_ipd::Parameters& p) { p.theta = -0.1; });
  bad([](pcl_ipd::Parameters& p) { p.theta = M_PI / 2; });
  bad([](pcl_ipd::Parameters& p) { p.theta = std::numeric_limits<double>::quiet_NaN(); });
  bad([](pcl_ipd::Parameters& p) { p.k_nearest = 2; });
  bad([](pcl_ipd::Parameters& p) { p.retry_passes = -1; });
  bad([](pcl_ipd::Parameters& p) { p.min_tunnel_edges = 2; });
  bad([](pcl_ipd::Parameters& p) { p.up = Eigen::Vector3d::Zero(); });
  bad([](pcl_ipd::Parameters& p) { p.max_normal_deviation = 0; });
}

TEST(BadInput, IndicesSelectASubsetAndOutputIndexesTheWholeCloud) {
  const Sample s = twoSpheres(3000, 6);
  Cloud::Ptr cloud = toCloud(s.points);
  // Only the sphere on the positive x side.
  pcl::IndicesPtr subset(new pcl::Indices);
  for (int p = 0; p < static_cast<int>(cloud->size()); ++p)
    if ((*cloud)[p].x > 0) subset->push_back(p);
  subset->push_back(-5); // invalid entries are ignored
  subset->push_back(static_cast<int>(cloud->size()) + 10);
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  ipd.setIndices(subset);
  ipd.setInputCloud(cloud);
  pcl::PolygonMesh mesh;
  ipd.reconstruct(mesh);
  EXPECT_EQ(mesh.cloud.width * mesh.cloud.height, cloud->size());
  const Triangles tris = toTriangles(mesh.polygons);
  const MeshReport m = checkMesh(s.points, tris);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_EQ(m.components, 1u);
  EXPECT_EQ(m.boundary_edges, 0u);
  for (const auto& t : tris)
    for (int v : t) EXPECT_GT((*cloud)[v].x, 0.f);
}

TEST(BadInput, OrganizedCloudWithHoles) {
  // A range-image-like grid with NaN pixels: organised, not dense.
  Cloud::Ptr cloud(new Cloud(60, 40));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < 40; ++r)
    for (int c = 0; c < 60; ++c) {
      auto& p = cloud->at(c, r);
      const bool hole = (r - 20) * (r - 20) + (c - 30) * (c - 30) < 36;
      p = hole ? pcl::PointXYZ(nan, nan, nan)
               : pcl::PointXYZ(0.01f * c, 0.01f * r, 0.002f * std::sin(0.3f * c));
    }
  cloud->is_dense = false;
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  const IpdRun r = reconstruct<pcl::PointXYZ>(cloud, ipd);
  ASSERT_FALSE(r.triangles.empty());
  const MeshReport m = checkMesh(toPoints(*cloud), r.triangles);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_EQ(m.boundary_loops, 2u) << m.summary();
}

TEST(BadInput, RandomNoiseBallStaysClean) {
  // No surface at all: whatever comes out must still be a valid mesh, and it must terminate.
  Points pts;
  std::uint64_t state = 12345;
  const auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (int p = 0; p < 3000; ++p) pts.emplace_back(next(), next(), next());
  const IpdRun r = reconstruct(pts);
  expectClean(pts, r.triangles);
}

} // namespace
} // namespace pcl_ipd_test
