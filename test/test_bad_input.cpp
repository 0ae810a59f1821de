// Bad input never crashes or hangs: it gets an error or warning and an empty or partial mesh, and
// whatever triangles come out are still clean and index the input cloud.
#include "run_ipd.h"

#include <pcl_ipd/engine/reconstruct.h>

#include <support/mesh_checker.h>
#include <support/shapes.h>

#include <gtest/gtest.h>
#include <pcl/common/io.h>

#include <cmath>
#include <functional>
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
  for (int p : bad) EXPECT_EQ(r.states[p], pcl_ipd::PointState::None);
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

// --- hostile values and coordinates ---------------------------------------------------------

pcl_ipd::Result runDouble(const Points& pts, const pcl_ipd::Parameters& p = {}) {
  return pcl_ipd::reconstructPoints(pts, {}, p);
}

TEST(BadInput, EveryParameterAtExtremesGivesAnErrorOrAMesh) {
  const Sample s = sphere(600, 6);
  constexpr double inf = std::numeric_limits<double>::infinity();
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  constexpr int big = std::numeric_limits<int>::max(), small = std::numeric_limits<int>::min();
  using P = pcl_ipd::Parameters;
  const std::vector<std::function<void(P&)>> rejected = {
      [](P& p) { p.k_nearest = big; }, // k + 5 used to overflow and crash
      [](P& p) { p.k_nearest = big - 4; },
      [](P& p) { p.k_nearest = small; },
      [](P& p) { p.k_nearest = pcl_ipd::kMaxKNearest + 1; },
      [](P& p) { p.theta = inf; },
      [](P& p) { p.min_triangle_angle = nan; },
      [](P& p) { p.max_normal_deviation = -inf; },
      [](P& p) { p.preferred_max_fold = nan; },
      [](P& p) { p.max_surface_deviation = inf; },
      [](P& p) { p.retry_passes = big; },
      [](P& p) { p.max_hole_edges = big; }, // 3 * max_hole_edges used to overflow
      [](P& p) { p.max_hole_edges = small; },
      [](P& p) { p.min_tunnel_edges = small; },
      [](P& p) { p.energy = static_cast<pcl_ipd::EnergyMode>(200); },
      [=](P& p) { p.up = Eigen::Vector3d(nan, 0, 1); },
      [=](P& p) { p.up = Eigen::Vector3d(inf, 0, 0); },
  };
  for (std::size_t c = 0; c < rejected.size(); ++c) {
    P p;
    rejected[c](p);
    const pcl_ipd::Result r = runDouble(s.points, p);
    EXPECT_FALSE(r.ok) << "case " << c;
    EXPECT_TRUE(r.triangles.empty()) << "case " << c;
    EXPECT_FALSE(r.message.empty()) << "case " << c;
    const IpdRun t = reconstruct(s.points, p); // the PCL class validates the same way
    EXPECT_TRUE(t.triangles.empty()) << "case " << c;
    EXPECT_EQ(t.summary.message, r.message) << "case " << c;
  }
  const std::vector<std::function<void(P&)>> accepted = {
      [](P& p) { p.k_nearest = pcl_ipd::kMaxKNearest; }, // clamped to the cloud, with a warning
      [](P& p) { p.min_tunnel_edges = big; },
      [](P& p) { p.retry_passes = pcl_ipd::kMaxRetryPasses; },
      [](P& p) { p.max_hole_edges = pcl_ipd::kMaxHoleEdges; },
      [](P& p) { p.up = Eigen::Vector3d(1e300, 1e300, 0); },
      [](P& p) { p.up = Eigen::Vector3d(0, 0, 1e-300); },
      [](P& p) { p.theta = 0; },
      [](P& p) { p.max_surface_deviation = M_PI / 2; },
  };
  for (std::size_t c = 0; c < accepted.size(); ++c) {
    P p;
    accepted[c](p);
    const pcl_ipd::Result r = runDouble(s.points, p);
    EXPECT_TRUE(r.ok) << "case " << c << ": " << r.message;
    expectClean(s.points, r.triangles);
  }
}

TEST(BadInput, KIsClampedToTheDistinctPointsWithAWarning) {
  const Sample s = sphere(60, 7);
  Points pts = s.points;
  pts.insert(pts.end(), s.points.begin(), s.points.end());
  pcl_ipd::Parameters p;
  p.k_nearest = 400;
  const pcl_ipd::Result r = runDouble(pts, p);
  ASSERT_TRUE(r.ok) << r.message;
  bool warned = false;
  const std::string clamped = "using " + std::to_string(s.points.size() - 1);
  for (const auto& w : r.warnings) warned = warned || w.find(clamped) != std::string::npos;
  EXPECT_TRUE(warned);
  expectClean(pts, r.triangles);
}

TEST(BadInput, CopiesNeverCrowdOutNeighbours) {
  // Every point ten times (exactly, or within 1e-9 spacings): the same closed sphere as one copy.
  const Sample s = sphere(5000, 8);
  for (const double jitter : {0.0, 1e-11}) {
    Points pts;
    for (int copy = 0; copy < 10; ++copy)
      for (const auto& q : s.points) pts.push_back(q + Eigen::Vector3d::Constant(copy * jitter));
    for (const bool pcl_class : {false, true}) {
      const Triangles tris = pcl_class ? reconstruct(pts).triangles : runDouble(pts).triangles;
      const MeshReport m = checkMesh(pts, tris);
      EXPECT_TRUE(m.isCleanManifold()) << jitter << ": " << m.summary();
      EXPECT_EQ(m.components, 1u) << jitter << " " << pcl_class;
      EXPECT_EQ(m.boundary_edges, 0u) << jitter << " " << pcl_class;
      EXPECT_EQ(m.vertices_used, s.points.size()) << jitter << " " << pcl_class;
    }
  }
}

TEST(BadInput, IdenticalAndNearIdenticalSetsFailFast) {
  // Both used to take a k-d tree query per point that visited every other point.
  const pcl_ipd::Result same = runDouble(Points(200000, Eigen::Vector3d(3, -1, 7)));
  EXPECT_FALSE(same.ok);
  EXPECT_NE(same.message.find("distinct"), std::string::npos) << same.message;
  EXPECT_EQ(same.duplicates, 199999u);
  // Within a few rounding errors of 1e6: one point written differently.
  Points near;
  double x = 1e6;
  for (int p = 0; p < 100000; ++p) {
    near.emplace_back(x, 1e6, 1e6);
    if (p % 3 == 0) x = std::nextafter(x, 2e6);
  }
  const pcl_ipd::Result r = runDouble(near);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("rounding"), std::string::npos) << r.message;
}

// Points on a grid of 2^-24 input units: adding any offset up to 2^28 to them is exact in double,
// so a run that works relative to a local origin must see the same cloud at every offset.
Points onDyadicGrid(const Points& pts) {
  Points q;
  for (const auto& p : pts) q.push_back((p * 16777216.0).array().round().matrix() / 16777216.0);
  return q;
}

TEST(BadInput, GeoreferencedCloudsGiveTheSameFacesAsAtTheOrigin) {
  for (const auto& [shape, scale] :
       {std::make_pair(std::string("sphere"), 1.0), std::make_pair(std::string("plane"), 1000.0)}) {
    const Sample s = shape == "sphere"
                         ? sphere(4000, 9, 1.0, Eigen::Vector3d::Zero(), Sampling::Random)
                         : planeWithHole(4000, 9, Sampling::Random);
    Points base;
    for (const auto& p : s.points) base.push_back(p * scale); // a 1 m ball or a 1 km terrain
    base = onDyadicGrid(base);
    const pcl_ipd::Result at_origin = runDouble(base);
    ASSERT_TRUE(at_origin.ok) << at_origin.message;
    expectClean(base, at_origin.triangles);
    for (const Eigen::Vector3d& offset :
         {Eigen::Vector3d(1e5, 1e5, 0), Eigen::Vector3d(4.5e5, 5.4e6, 120),
          Eigen::Vector3d(-3e7, 2e7, 1e7), Eigen::Vector3d(1e8, 1e8, 1e8)}) {
      Points moved;
      for (const auto& p : base) moved.push_back(p + offset);
      const pcl_ipd::Result r = runDouble(moved);
      EXPECT_EQ(r.triangles, at_origin.triangles) << shape << " at " << offset.transpose();
      expectClean(moved, r.triangles);
    }
  }
}

TEST(BadInput, FarOutliersDoNotCostTheRestItsPrecision) {
  const Sample s = sphere(8000, 10);
  const pcl_ipd::Result clean = runDouble(s.points);
  for (const double far : {1e15, 1e17, 1e300}) {
    Points pts = s.points;
    pts.emplace_back(far, -far, far);
    const pcl_ipd::Result r = runDouble(pts);
    ASSERT_TRUE(r.ok) << far << ": " << r.message;
    const MeshReport m = checkMesh(pts, r.triangles);
    EXPECT_TRUE(m.isCleanManifold()) << far << ": " << m.summary();
    EXPECT_EQ(m.boundary_edges, 0u) << far;
    EXPECT_EQ(r.triangles.size(), clean.triangles.size()) << far;
  }
}

TEST(BadInput, AFarOutlierDoesNotMakeASmallCloudCopies) {
  // With fewer points than k, every list holds the outlier: it must not set the copy scale.
  Points pts;
  for (int x = 0; x < 5; ++x)
    for (int y = 0; y < 4; ++y) pts.emplace_back(x, y, 0.1 * ((x * y) % 3));
  for (const double far : {1e7, 1e12}) {
    Points with = pts;
    with.emplace_back(far, far, 0);
    const pcl_ipd::Result r = runDouble(with);
    ASSERT_TRUE(r.ok) << far << ": " << r.message;
    EXPECT_EQ(r.duplicates, 0u) << far;
    const MeshReport m = checkMesh(with, r.triangles);
    EXPECT_TRUE(m.isCleanManifold()) << m.summary();
    EXPECT_EQ(m.vertices_used, pts.size()) << far;
  }
}

TEST(BadInput, CoordinatesBeyondTheEnginesRangeAreSkipped) {
  Points pts = sphere(2000, 12).points;
  pts.emplace_back(1.5e308, -1.5e308, 0); // its squared distances would overflow
  pts.emplace_back(-1.7e308, 0, 1.7e308);
  const pcl_ipd::Result r = runDouble(pts);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.states[pts.size() - 1], pcl_ipd::PointState::None);
  EXPECT_EQ(r.states[pts.size() - 2], pcl_ipd::PointState::None);
  const MeshReport m = checkMesh(pts, r.triangles);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_EQ(m.boundary_edges, 0u);
}

TEST(BadInput, FloatCloudsFarFromTheOriginStayClean) {
  // At 1e6, float storage rounds to 1/16: the sphere becomes a lattice full of coplanar and
  // cocircular points. The mesh must still be valid, on the coordinates the cloud holds.
  for (const auto& [radius, offset] : {std::make_pair(20.0, 1e6), std::make_pair(20.0, 3e6),
                                       std::make_pair(1.0, 1e6), std::make_pair(3.0, 1e6)}) {
    const Sample s = sphere(6000, 11, radius);
    Points pts;
    for (const auto& p : s.points)
      pts.push_back(p + Eigen::Vector3d(offset, -offset, 0.5 * offset));
    Cloud::Ptr cloud = toCloud(pts);
    pcl::ImprovedIPD<pcl::PointXYZ> ipd;
    const IpdRun r = reconstruct<pcl::PointXYZ>(cloud, ipd);
    ASSERT_FALSE(r.triangles.empty()) << radius << " " << offset << ": " << r.summary.message;
    const MeshReport m = checkMesh(toPoints(*cloud), r.triangles);
    EXPECT_TRUE(m.isCleanManifold()) << radius << " " << offset << ": " << m.summary();
  }
}

} // namespace
} // namespace pcl_ipd_test
