// Organized clouds on their pixel grid (docs/algorithm.md §10): simulated depth-camera and LiDAR
// scans with ground truth, the bundled RGB-D frames against OrganizedFastMesh, and the ways an
// image can be wrong.
#include <pcl_ipd/engine/organized.h>
#include <pcl_ipd/engine/reconstruct.h>
#include <pcl_ipd/improved_ipd.h>

#include <support/mesh_checker.h>
#include <support/scans.h>

#include <gtest/gtest.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/surface/organized_fast_mesh.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace {

using pcl_ipd_test::checkMesh;
using pcl_ipd_test::ImageScan;
using pcl_ipd_test::MeshReport;
using pcl_ipd_test::Points;
using pcl_ipd_test::ScanFaults;
using pcl_ipd_test::Triangles;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

const std::string kDemo = PCL_IPD_DEMO_DATA_DIR;

Cloud::Ptr toCloud(const ImageScan& s) {
  Cloud::Ptr c(new Cloud(s.width, s.height));
  for (std::size_t p = 0; p < s.points.size(); ++p)
    (*c)[p].getVector3fMap() = s.points[p].cast<float>();
  c->is_dense = false;
  return c;
}

struct GridRun {
  std::vector<pcl::Vertices> polygons;
  Triangles tris;
  Points pts;
  pcl_ipd::Result summary;
  std::vector<pcl_ipd::PointState> states;
  std::size_t loops = 0;
};

template <class PointT>
GridRun mesh(const typename pcl::PointCloud<PointT>::ConstPtr& c,
             const pcl_ipd::Parameters& params = {}, const pcl::IndicesPtr& indices = nullptr) {
  pcl::ImprovedIPD<PointT> ipd;
  ipd.setParameters(params);
  ipd.setInputCloud(c);
  if (indices) ipd.setIndices(indices);
  GridRun r;
  ipd.reconstruct(r.polygons);
  r.summary = ipd.getRunSummary();
  r.states = ipd.getPointStateValues();
  r.loops = ipd.getBoundaryLoops().size();
  r.pts.resize(c->size());
  for (std::size_t p = 0; p < c->size(); ++p)
    r.pts[p] = (*c)[p].getVector3fMap().template cast<double>();
  for (const auto& v : r.polygons)
    r.tris.push_back({static_cast<int>(v.vertices[0]), static_cast<int>(v.vertices[1]),
                      static_cast<int>(v.vertices[2])});
  return r;
}

std::size_t finite(const Points& pts) {
  std::size_t n = 0;
  for (const auto& p : pts) n += p.allFinite();
  return n;
}

// Triangles whose normal points away from the sensor at `origin`.
std::size_t facingAway(const GridRun& r, const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) {
  std::size_t n = 0;
  for (const auto& t : r.tris) {
    const Eigen::Vector3d nrm = (r.pts[t[1]] - r.pts[t[0]]).cross(r.pts[t[2]] - r.pts[t[0]]);
    n += !(nrm.dot(origin - r.pts[t[0]]) > 0);
  }
  return n;
}

// Triangles joining a floating solid to anything else: across a depth discontinuity.
std::size_t bridges(const GridRun& r, const ImageScan& s) {
  std::size_t n = 0;
  for (const auto& t : r.tris) {
    const int a = s.solid[t[0]], b = s.solid[t[1]], c = s.solid[t[2]];
    const bool mixed = a != b || b != c;
    n += mixed && (s.floating[a] || s.floating[b] || s.floating[c]);
  }
  return n;
}

// The guarantees on a grid run, and the ground truth the scan knows.
void expectGood(const GridRun& r, const ImageScan& s, const char* projection, double min_coverage,
                const Eigen::Vector3d& sensor = Eigen::Vector3d::Zero()) {
  ASSERT_TRUE(r.summary.ok) << r.summary.message;
  EXPECT_EQ(r.summary.method, "grid");
  EXPECT_EQ(r.summary.projection, projection);
  const MeshReport m = checkMesh(r.pts, r.tris);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_EQ(facingAway(r, sensor), 0u);
  EXPECT_EQ(bridges(r, s), 0u);
  EXPECT_GE(static_cast<double>(m.vertices_used), min_coverage * finite(r.pts)) << m.summary();
  EXPECT_EQ(r.loops, m.boundary_loops);
  EXPECT_EQ(static_cast<std::size_t>(r.summary.components), m.components);
  for (const auto& t : r.tris)
    for (const int v : t) ASSERT_TRUE(r.pts[v].allFinite());
}

TEST(Organized, DepthCameraIsMeshedOnItsGrid) {
  const ImageScan s = pcl_ipd_test::depthCameraScan(320, 240, 1);
  const GridRun r = mesh<pcl::PointXYZ>(toCloud(s));
  expectGood(r, s, "pinhole", 0.99);
  // The wall with the floor, the sphere and the box: three pieces, as the scene has.
  EXPECT_EQ(r.summary.components, 3);
  EXPECT_EQ(r.summary.off_grid, 0u);
}

TEST(Organized, NoisyDepthCameraWithDropouts) {
  for (const double noise : {0.001, 0.003, 0.01}) {
    ScanFaults f;
    f.range_noise = noise;
    f.dropout = 0.05;
    const ImageScan s = pcl_ipd_test::depthCameraScan(320, 240, 7, f);
    const GridRun r = mesh<pcl::PointXYZ>(toCloud(s));
    SCOPED_TRACE(noise);
    expectGood(r, s, "pinhole", 0.95);
    // Lost returns are single pixels: their holes are closed, not left.
    EXPECT_GT(r.summary.holes_filled, 100u);
  }
}

TEST(Organized, LidarRangeImageIsSpherical) {
  ScanFaults f;
  f.range_noise = 0.002;
  f.dropout = 0.03;
  for (const ScanFaults& faults : {ScanFaults{}, f}) {
    const ImageScan s = pcl_ipd_test::lidarRangeImage(32, 1024, 3, faults);
    const GridRun r = mesh<pcl::PointXYZ>(toCloud(s));
    SCOPED_TRACE(faults.dropout);
    expectGood(r, s, "spherical", 0.93);
  }
}

// Points pushed off their pixel's ray are left out where a fraction of a pixel would already let
// triangles overlap as seen from the sensor; past 2 % the cloud is grown instead, or refused.
TEST(Organized, PointsOffTheirRays) {
  ScanFaults slight;
  slight.lateral_noise = 0.03;
  const ImageScan a = pcl_ipd_test::depthCameraScan(160, 120, 5, slight);
  const GridRun ra = mesh<pcl::PointXYZ>(toCloud(a));
  expectGood(ra, a, "pinhole", 0.97);

  ScanFaults heavy;
  heavy.lateral_noise = 0.5;
  const ImageScan b = pcl_ipd_test::depthCameraScan(160, 120, 5, heavy);
  const GridRun grown = mesh<pcl::PointXYZ>(toCloud(b));
  ASSERT_TRUE(grown.summary.ok) << grown.summary.message;
  EXPECT_EQ(grown.summary.method, "growth");
  EXPECT_TRUE(checkMesh(grown.pts, grown.tris, false).isCleanManifold());

  pcl_ipd::Parameters always;
  always.grid_mode = pcl_ipd::GridMode::Always;
  const GridRun refused = mesh<pcl::PointXYZ>(toCloud(b), always);
  EXPECT_FALSE(refused.summary.ok);
  EXPECT_NE(refused.summary.message.find("off the grid"), std::string::npos)
      << refused.summary.message;
  EXPECT_TRUE(refused.polygons.empty());
}

// The sensor pose decides the rays: a cloud moved with its pose is the same image, one moved
// without it is not.
TEST(Organized, SensorPoseIsUsed) {
  const ImageScan s = pcl_ipd_test::depthCameraScan(160, 120, 2);
  const GridRun base = mesh<pcl::PointXYZ>(toCloud(s));
  ASSERT_EQ(base.summary.method, "grid");
  const Eigen::Quaternionf rot(
      Eigen::AngleAxisf(0.7f, Eigen::Vector3f(0.3f, 1.0f, -0.2f).normalized()));
  const Eigen::Vector3f shift(5.0f, -2.0f, 1.5f);
  Cloud::Ptr moved = toCloud(s);
  for (auto& p : *moved)
    if (std::isfinite(p.x)) p.getVector3fMap() = rot * p.getVector3fMap() + shift;
  const GridRun lost = mesh<pcl::PointXYZ>(moved);
  EXPECT_EQ(lost.summary.method, "growth");
  moved->sensor_origin_ = Eigen::Vector4f(shift.x(), shift.y(), shift.z(), 0.0f);
  moved->sensor_orientation_ = rot;
  const GridRun posed = mesh<pcl::PointXYZ>(moved);
  expectGood(posed, s, "pinhole", 0.99, shift.cast<double>());
  // Float rounding of the moved points may flip a borderline test, no more.
  EXPECT_NEAR(static_cast<double>(posed.tris.size()), static_cast<double>(base.tris.size()),
              0.001 * base.tris.size());
}

TEST(Organized, IndicesSelectPixels) {
  const ImageScan s = pcl_ipd_test::depthCameraScan(160, 120, 4);
  pcl::IndicesPtr left(new pcl::Indices);
  for (int v = 0; v < s.height; ++v)
    for (int u = 0; u < s.width / 2; ++u) left->push_back(v * s.width + u);
  const GridRun r = mesh<pcl::PointXYZ>(toCloud(s), {}, left);
  ASSERT_TRUE(r.summary.ok);
  EXPECT_EQ(r.summary.method, "grid");
  EXPECT_FALSE(r.tris.empty());
  for (const auto& t : r.tris)
    for (const int v : t) EXPECT_LT(v % s.width, s.width / 2);
  for (int v = 0; v < s.height; ++v)
    EXPECT_EQ(r.states[v * s.width + s.width - 1], pcl_ipd::PointState::None);
  EXPECT_TRUE(checkMesh(r.pts, r.tris).isCleanManifold());
}

TEST(Organized, SameMeshEveryRunAndThreadCount) {
  ScanFaults f;
  f.range_noise = 0.003;
  f.dropout = 0.05;
  const Cloud::Ptr c = toCloud(pcl_ipd_test::depthCameraScan(320, 240, 9, f));
  const GridRun a = mesh<pcl::PointXYZ>(c);
  const GridRun b = mesh<pcl::PointXYZ>(c);
  EXPECT_EQ(a.tris, b.tris);
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const GridRun one = mesh<pcl::PointXYZ>(c);
  omp_set_num_threads(2);
  const GridRun two = mesh<pcl::PointXYZ>(c);
  omp_set_num_threads(threads);
  EXPECT_EQ(one.tris, two.tris);
  EXPECT_EQ(one.tris, a.tris);
  EXPECT_EQ(one.states, two.states);
  EXPECT_EQ(one.loops, two.loops);
#endif
}

// Holes whose boundary runs straight along rows and columns: their ears must not be three pixels
// of one row (edge-on to the sensor, and free to cross the mesh), whatever the rounding. Exact
// doubles with random depths, as a reviewer's fuzzing found them.
TEST(Organized, StraightHoleRimsAndExtremeScales) {
  pcl_ipd::Parameters params;
  params.max_hole_edges = 100;
  params.grid_mode = pcl_ipd::GridMode::Always;
  std::size_t closed = 0;
  for (std::uint64_t seed = 1; seed <= 3000; ++seed) {
    std::mt19937_64 rng(seed);
    const auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
    pcl_ipd::GridInput in;
    in.width = 5 + static_cast<int>(rng() % 8);
    in.height = 5 + static_cast<int>(rng() % 6);
    const double amp = 0.2 + 2.0 * uniform();
    for (int v = 0; v < in.height; ++v)
      for (int u = 0; u < in.width; ++u) {
        const double z = 1.0 + amp * uniform();
        const bool hole = u >= 2 && u <= in.width - 3 && v >= 2 && v <= in.height - 3;
        in.points.push_back(hole ? Eigen::Vector3d::Constant(NAN)
                                 : Eigen::Vector3d(0.1 * u * z, 0.1 * v * z, z));
      }
    const pcl_ipd::Result r = pcl_ipd::triangulateGrid(in, params);
    ASSERT_TRUE(r.ok) << r.message;
    closed += r.holes_filled;
    const MeshReport m = checkMesh(in.points, r.triangles);
    ASSERT_TRUE(m.isCleanManifold()) << "seed " << seed << ": " << m.summary();
  }
  EXPECT_GT(closed, 0u);
  // The same small image at every scale up to the engine's largest coordinates: the rule's
  // products must neither overflow nor underflow.
  const ImageScan s = pcl_ipd_test::depthCameraScan(40, 30, 3);
  std::size_t reference = 0;
  for (const double scale : {1e-100, 1e-20, 1.0, 1e20, 1e100, 1e140}) {
    pcl_ipd::GridInput in;
    in.width = s.width;
    in.height = s.height;
    for (const auto& p : s.points) in.points.push_back(p * scale);
    const pcl_ipd::Result r = pcl_ipd::triangulateGrid(in, {});
    SCOPED_TRACE(scale);
    ASSERT_TRUE(r.ok) << r.message;
    if (reference == 0) reference = r.triangles.size();
    EXPECT_NEAR(static_cast<double>(r.triangles.size()), static_cast<double>(reference), 2.0);
    // Checked on the unscaled points: the checker's own products would not survive 1e140.
    const MeshReport m = checkMesh(s.points, r.triangles);
    EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  }
}

TEST(Organized, ModesAndEdgeCases) {
  const ImageScan s = pcl_ipd_test::depthCameraScan(64, 48, 6);
  pcl_ipd::Parameters never;
  never.grid_mode = pcl_ipd::GridMode::Never;
  EXPECT_EQ(mesh<pcl::PointXYZ>(toCloud(s), never).summary.method, "growth");

  // Every pixel without a return: an error, not a crash.
  Cloud::Ptr empty(new Cloud(32, 24));
  for (auto& p : *empty) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  empty->is_dense = false;
  const GridRun none = mesh<pcl::PointXYZ>(empty);
  EXPECT_FALSE(none.summary.ok);
  EXPECT_TRUE(none.polygons.empty());

  // The smallest image: 2 x 2 pixels, one cell.
  ImageScan tiny = pcl_ipd_test::depthCameraScan(2, 2, 1);
  const GridRun one_cell = mesh<pcl::PointXYZ>(toCloud(tiny));
  EXPECT_EQ(one_cell.summary.method, "grid");
  EXPECT_EQ(one_cell.tris.size(), 2u);

  // A discontinuity test that cuts everything: no triangle, and a message saying why.
  pcl_ipd::Parameters strict;
  strict.max_edge_length = {1e-9, 0, 0};
  const GridRun cut = mesh<pcl::PointXYZ>(toCloud(s), strict);
  EXPECT_FALSE(cut.summary.ok);
  EXPECT_NE(cut.summary.message.find("no triangle"), std::string::npos) << cut.summary.message;

  // A sensor pose that is no pose: an error saying so. A tiny quaternion is a rotation all the
  // same.
  pcl_ipd::GridInput posed;
  posed.width = s.width;
  posed.height = s.height;
  posed.points = s.points;
  posed.sensor_origin = Eigen::Vector3d(0, NAN, 0);
  EXPECT_NE(pcl_ipd::triangulateGrid(posed, {}).message.find("sensor pose"), std::string::npos);
  posed.sensor_origin.setZero();
  posed.sensor_orientation = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_NE(pcl_ipd::triangulateGrid(posed, {}).message.find("sensor pose"), std::string::npos);
  posed.sensor_orientation = Eigen::Quaterniond(1e-170, 0, 0, 0);
  EXPECT_TRUE(pcl_ipd::triangulateGrid(posed, {}).ok);

  pcl_ipd::Parameters bad;
  bad.min_view_angle = 2.0;
  EXPECT_FALSE(mesh<pcl::PointXYZ>(toCloud(s), bad).summary.ok);
  bad = {};
  bad.max_depth_jump = -1;
  EXPECT_FALSE(mesh<pcl::PointXYZ>(toCloud(s), bad).summary.ok);
}

TEST(Organized, ProgressAndCancel) {
  const Cloud::Ptr c = toCloud(pcl_ipd_test::depthCameraScan(320, 240, 8));
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  ipd.setInputCloud(c);
  int calls = 0;
  bool grid_stage = true;
  ipd.setProgressCallback([&](const pcl_ipd::Progress& p) {
    grid_stage = grid_stage && std::string(p.stage) == "grid";
    return ++calls < 2; // cancel on the second report, after the first 128 of 239 rows of cells
  });
  std::vector<pcl::Vertices> polygons;
  ipd.reconstruct(polygons);
  EXPECT_TRUE(grid_stage);
  EXPECT_EQ(calls, 2);
  EXPECT_TRUE(ipd.wasCancelled());
  EXPECT_FALSE(polygons.empty());
  for (const auto& v : polygons) EXPECT_LT(v.vertices[0], 130u * 320u); // the rows made
  Points pts(c->size());
  for (std::size_t p = 0; p < c->size(); ++p) pts[p] = (*c)[p].getVector3fMap().cast<double>();
  Triangles tris;
  for (const auto& v : polygons)
    tris.push_back({static_cast<int>(v.vertices[0]), static_cast<int>(v.vertices[1]),
                    static_cast<int>(v.vertices[2])});
  EXPECT_TRUE(checkMesh(pts, tris).isCleanManifold());
}

// The bundled RGB-D frames: every guarantee, in no more holes than OrganizedFastMesh leaves
// (configured as its users do: 1 cm + 0.02 range^2), whose mesh has non-manifold vertices.
TEST(Organized, RgbdFramesAgainstOrganizedFastMesh) {
  for (const char* name : {"table_scene_mug_stereo_textured.pcd", "office1.pcd"}) {
    SCOPED_TRACE(name);
    pcl::PointCloud<pcl::PointXYZRGBA>::Ptr c(new pcl::PointCloud<pcl::PointXYZRGBA>);
    ASSERT_EQ(pcl::io::loadPCDFile(kDemo + "/" + name, *c), 0);
    ASSERT_GT(c->height, 1u);
    const GridRun r = mesh<pcl::PointXYZRGBA>(c);
    ASSERT_TRUE(r.summary.ok) << r.summary.message;
    EXPECT_EQ(r.summary.method, "grid");
    const MeshReport m = checkMesh(r.pts, r.tris);
    EXPECT_TRUE(m.isCleanManifold()) << m.summary();
    EXPECT_EQ(facingAway(r), 0u);

    pcl::OrganizedFastMesh<pcl::PointXYZRGBA> ofm;
    ofm.setInputCloud(c);
    ofm.setTriangulationType(pcl::OrganizedFastMesh<pcl::PointXYZRGBA>::TRIANGLE_ADAPTIVE_CUT);
    ofm.setMaxEdgeLength(0.01f, 0.0f, 0.02f);
    std::vector<pcl::Vertices> theirs;
    ofm.reconstruct(theirs);
    Triangles ot;
    for (const auto& v : theirs)
      ot.push_back({static_cast<int>(v.vertices[0]), static_cast<int>(v.vertices[1]),
                    static_cast<int>(v.vertices[2])});
    const MeshReport o = checkMesh(r.pts, ot, false);
    EXPECT_LE(m.boundary_loops, o.boundary_loops)
        << "ours: " << m.summary() << "\nOFM: " << o.summary();
    EXPECT_GE(m.vertices_used, static_cast<std::size_t>(0.999 * o.vertices_used));
  }
}

} // namespace

namespace {

// Triangles facing away from their sensor by more than the growth allows a scan's triangles
// (a cosine below -0.3, docs/algorithm.md §4 rule 10): back faces, which no sensor saw.
std::size_t backFaces(const Points& pts, const Triangles& tris,
                      const std::function<Eigen::Vector3d(int)>& sensor_of) {
  std::size_t n = 0;
  for (const auto& t : tris) {
    const Eigen::Vector3d nrm = (pts[t[1]] - pts[t[0]]).cross(pts[t[2]] - pts[t[0]]).normalized();
    const Eigen::Vector3d at = (pts[t[0]] + pts[t[1]] + pts[t[2]]) / 3.0;
    n += nrm.dot((sensor_of(t[0]) - at).normalized()) < -0.3;
  }
  return n;
}

// Unorganized scans with a viewpoint (issue 12, part 2): seeds face the sensor, no triangle is
// a back face, and the mesh keeps the topology and coverage of the run without one. Flattened
// simulated scans, so the ground truth is known.
TEST(Viewpoint, UnorganizedScansFaceTheirSensor) {
  ScanFaults noisy;
  noisy.range_noise = 0.001;
  noisy.dropout = 0.02;
  const Eigen::Vector3d shift(3.0, -1.0, 2.0);
  for (const bool lidar : {false, true})
    for (const ScanFaults& f : {ScanFaults{}, noisy}) {
      SCOPED_TRACE(std::string(lidar ? "lidar" : "depth camera") +
                   (f.dropout > 0 ? ", noisy" : ""));
      const ImageScan s = lidar ? pcl_ipd_test::lidarRangeImage(32, 512, 4, f)
                                : pcl_ipd_test::depthCameraScan(160, 120, 4, f);
      Cloud::Ptr c(new Cloud);
      for (const auto& p : s.points)
        if (p.allFinite()) {
          pcl::PointXYZ q;
          q.getVector3fMap() = (p + shift).cast<float>();
          c->push_back(q);
        }
      c->sensor_origin_ = Eigen::Vector4f(shift.x(), shift.y(), shift.z(), 0.0f);
      const GridRun plain = mesh<pcl::PointXYZ>(c);
      pcl::ImprovedIPD<pcl::PointXYZ> ipd;
      ipd.setInputCloud(c);
      ipd.setUseSensorOrigin(true);
      std::vector<pcl::Vertices> polygons;
      ipd.reconstruct(polygons);
      GridRun seen = plain;
      seen.tris.clear();
      for (const auto& v : polygons)
        seen.tris.push_back({static_cast<int>(v.vertices[0]), static_cast<int>(v.vertices[1]),
                             static_cast<int>(v.vertices[2])});
      const auto sensor = [&](int) { return shift; };
      const MeshReport without = checkMesh(plain.pts, plain.tris, false);
      const MeshReport mr = checkMesh(seen.pts, seen.tris, false);
      EXPECT_EQ(backFaces(seen.pts, seen.tris, sensor), 0u);
      EXPECT_LE(mr.boundary_loops, without.boundary_loops + 2) << mr.summary();
      EXPECT_LE(mr.components, without.components);
      EXPECT_GE(mr.vertices_used, static_cast<std::size_t>(0.999 * without.vertices_used));
      EXPECT_TRUE(mr.isCleanManifold()) << mr.summary();
      EXPECT_EQ(mr.boundary_loops, ipd.getBoundaryLoops().size());
      // Loops still run along the front: the triangle on each loop edge s -> t traverses t -> s.
      std::set<std::pair<int, int>> directed;
      for (const auto& t : seen.tris)
        for (int k = 0; k < 3; ++k) directed.insert({t[k], t[(k + 1) % 3]});
      for (const auto& loop : ipd.getBoundaryLoops())
        for (std::size_t i = 0; i < loop.size(); ++i)
          ASSERT_TRUE(directed.count({loop[(i + 1) % loop.size()], loop[i]}));
      const double away = static_cast<double>(facingAway(seen, shift)) / seen.tris.size();
      EXPECT_LT(away, f.dropout > 0 ? 0.03 : 0.001);
      // Without the viewpoint a component faces whichever way its seed did.
      EXPECT_GT(static_cast<double>(facingAway(plain, shift)) / plain.tris.size(), 0.2);

      // Grown in blocks, each block's seeds and triangles face the sensor too.
      pcl::ImprovedIPD<pcl::PointXYZ> blocks;
      pcl_ipd::Parameters in_blocks;
      in_blocks.block_points = 4000;
      blocks.setParameters(in_blocks);
      blocks.setInputCloud(c);
      blocks.setUseSensorOrigin(true);
      std::vector<pcl::Vertices> block_polygons;
      blocks.reconstruct(block_polygons);
      EXPECT_GT(blocks.getRunSummary().blocks, 1);
      Triangles block_tris;
      for (const auto& v : block_polygons)
        block_tris.push_back({static_cast<int>(v.vertices[0]), static_cast<int>(v.vertices[1]),
                              static_cast<int>(v.vertices[2])});
      EXPECT_TRUE(checkMesh(seen.pts, block_tris, false).isCleanManifold());
      EXPECT_EQ(backFaces(seen.pts, block_tris, sensor), 0u);
    }
}

} // namespace

namespace {

// A scan that sees its surface only at grazing angles (a floor 10-20 m off, seen from 0.8 m
// above it): its seeds are all edge-on, and the last seed round still gives it a mesh.
TEST(Viewpoint, GrazingScanStillMeshes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(10.0, 20.0), y(-3.0, 3.0);
  Points pts(6000);
  for (auto& p : pts) p = Eigen::Vector3d(x(rng), y(rng), 0.0);
  pcl_ipd::Parameters params;
  params.use_viewpoint = true;
  params.viewpoint = Eigen::Vector3d(0.0, 0.0, 0.8);
  const pcl_ipd::Result r = pcl_ipd::reconstructPoints(pts, {}, params);
  ASSERT_TRUE(r.ok) << r.message;
  const MeshReport m = checkMesh(pts, r.triangles);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_GT(m.vertices_used, pts.size() * 99 / 100) << m.summary();
  for (const auto& t : r.triangles)
    ASSERT_GT((pts[t[1]] - pts[t[0]]).cross(pts[t[2]] - pts[t[0]]).z(), 0.0);
}

// The sensor outranks input normals, also where blocks are joined: a plate seen from above
// with normals pointing down is grown in blocks that all face up, and they join as one.
TEST(Viewpoint, SensorOutranksNormalsInBlocks) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Points pts(40000), normals(40000, -Eigen::Vector3d::UnitZ());
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), 0.0);
  pcl_ipd::Parameters params;
  params.use_viewpoint = true;
  params.viewpoint = Eigen::Vector3d(0.0, 0.0, 3.0);
  params.block_points = 5000;
  const pcl_ipd::Result r = pcl_ipd::reconstructPoints(pts, normals, params);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_GT(r.blocks, 1);
  const MeshReport m = checkMesh(pts, r.triangles);
  EXPECT_TRUE(m.isCleanManifold()) << m.summary();
  EXPECT_EQ(m.components, 1u) << m.summary();
  EXPECT_LE(m.boundary_loops, 2u) << m.summary();
  for (const auto& t : r.triangles)
    ASSERT_GT((pts[t[1]] - pts[t[0]]).cross(pts[t[2]] - pts[t[0]]).z(), 0.0);
}

// Two scans from opposite sides merged into one cloud: scan A from the origin looking along +z,
// scan B the same scene turned about y and seen from (0, 0, 10) looking back, so that its wall
// faces +z and A's sensor lies behind it. One viewpoint cannot orient both; each point's own can.
struct MergedScans {
  pcl::PointCloud<pcl::PointWithViewpoint>::Ptr cloud{new pcl::PointCloud<pcl::PointWithViewpoint>};
  std::size_t first_b = 0; ///< points of scan B come from here on
  Eigen::Vector3d sensor_a = Eigen::Vector3d::Zero(), sensor_b{0.0, 0.0, 10.0};
};

MergedScans mergedScans() {
  MergedScans m;
  const ImageScan s = pcl_ipd_test::depthCameraScan(160, 120, 4);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(pcl_ipd::kPi, Eigen::Vector3d::UnitY()).matrix();
  for (const bool b : {false, true}) {
    if (b) m.first_b = m.cloud->size();
    const Eigen::Vector3d sensor = b ? m.sensor_b : m.sensor_a;
    for (const auto& p : s.points) {
      if (!p.allFinite()) continue;
      const Eigen::Vector3d q = b ? Eigen::Vector3d(turn * p + sensor) : p;
      m.cloud->push_back(
          pcl::PointWithViewpoint(static_cast<float>(q.x()), static_cast<float>(q.y()),
                                  static_cast<float>(q.z()), static_cast<float>(sensor.x()),
                                  static_cast<float>(sensor.y()), static_cast<float>(sensor.z())));
    }
  }
  return m;
}

// Triangles of scan A facing away from sensor A, and of scan B from sensor B.
std::size_t facingAwayFromOwnSensor(const MergedScans& m, const std::vector<pcl::Vertices>& polys) {
  std::size_t n = 0;
  for (const auto& v : polys) {
    const auto at = [&](int k) {
      return (*m.cloud)[v.vertices[k]].getVector3fMap().cast<double>();
    };
    const Eigen::Vector3d a = at(0), nrm = (at(1) - a).cross(at(2) - a);
    const bool a_saw = static_cast<std::size_t>(v.vertices[0]) < m.first_b;
    const Eigen::Vector3d& sensor = a_saw ? m.sensor_a : m.sensor_b;
    n += !(nrm.dot(sensor - a) > 0);
  }
  return n;
}

// Per-point viewpoints (issue 12, part 2): the point type's vp_x, vp_y, vp_z, or an array the
// caller gives, turn each component to face the sensors of its points.
TEST(Viewpoint, MergedScansFaceEachPointsSensor) {
  const MergedScans m = mergedScans();
  using ViewCloud = pcl::PointCloud<pcl::PointWithViewpoint>;
  const auto run = [&](const std::function<void(pcl::ImprovedIPD<pcl::PointWithViewpoint>&)>& set,
                       std::string* message = nullptr, ViewCloud::Ptr cloud = nullptr) {
    pcl::ImprovedIPD<pcl::PointWithViewpoint> ipd;
    ipd.setInputCloud(cloud ? cloud : m.cloud);
    set(ipd);
    std::vector<pcl::Vertices> polys;
    ipd.reconstruct(polys);
    if (message) *message = ipd.getRunSummary().message;
    return polys;
  };
  // The point type's fields, by default.
  const auto own = run([](auto&) {});
  ASSERT_GT(own.size(), 20000u);
  Triangles tris;
  for (const auto& v : own)
    tris.push_back({static_cast<int>(v.vertices[0]), static_cast<int>(v.vertices[1]),
                    static_cast<int>(v.vertices[2])});
  Points pts;
  for (const auto& p : *m.cloud) pts.push_back(p.getVector3fMap().cast<double>());
  EXPECT_TRUE(checkMesh(pts, tris, false).isCleanManifold());
  // Grazing triangles at silhouettes may face away, as in a single scan (see above).
  EXPECT_LT(facingAwayFromOwnSensor(m, own), own.size() / 1000);
  EXPECT_EQ(backFaces(pts, tris,
                      [&](int v) {
                        return static_cast<std::size_t>(v) < m.first_b ? m.sensor_a : m.sensor_b;
                      }),
            0u);

  // One viewpoint turns scan B's wall away from its sensor.
  const auto one = run([&](auto& ipd) {
    ipd.setUseViewpointFields(false);
    ipd.setViewpoint(m.sensor_a);
  });
  EXPECT_GT(facingAwayFromOwnSensor(m, one), own.size() / 5);

  // An array given by the caller outranks the fields (here all wrong: scan A's sensor for
  // every point); where its entries are NaN, the single viewpoint stands in for them.
  ViewCloud::Ptr wrong(new ViewCloud(*m.cloud));
  for (auto& p : *wrong) {
    p.vp_x = static_cast<float>(m.sensor_a.x());
    p.vp_y = static_cast<float>(m.sensor_a.y());
    p.vp_z = static_cast<float>(m.sensor_a.z());
  }
  EXPECT_GT(facingAwayFromOwnSensor(m, run([](auto&) {}, nullptr, wrong)), own.size() / 5);
  auto given = std::make_shared<std::vector<Eigen::Vector3d>>(m.cloud->size(), m.sensor_b);
  for (std::size_t p = 0; p < m.first_b; ++p)
    (*given)[p] = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  const auto mixed = run(
      [&](auto& ipd) {
        ipd.setPointViewpoints(given);
        ipd.setViewpoint(m.sensor_a);
      },
      nullptr, wrong);
  EXPECT_EQ(facingAwayFromOwnSensor(m, mixed), facingAwayFromOwnSensor(m, own));
  // NaN entries and no single viewpoint: scan A has no sensor, and is still meshed.
  const auto half = run([&](auto& ipd) { ipd.setPointViewpoints(given); }, nullptr, wrong);
  std::size_t on_a = 0;
  for (const auto& v : half) on_a += static_cast<std::size_t>(v.vertices[0]) < m.first_b;
  EXPECT_GT(on_a, own.size() * 2 / 5);
  EXPECT_GT(half.size(), own.size() * 99 / 100);

  // Fields off and no viewpoint: the seeds decide, and scan B's wall faces the wrong way.
  const auto none = run([](auto& ipd) { ipd.setUseViewpointFields(false); });
  EXPECT_GT(facingAwayFromOwnSensor(m, none), own.size() / 5);

  // An array of the wrong size is an error, not a silent guess.
  std::string message;
  const auto bad = run(
      [&](auto& ipd) { ipd.setPointViewpoints(std::make_shared<std::vector<Eigen::Vector3d>>(3)); },
      &message);
  EXPECT_TRUE(bad.empty());
  EXPECT_NE(message.find("viewpoints were given"), std::string::npos) << message;
}

} // namespace
