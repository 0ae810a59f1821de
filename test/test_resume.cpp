// Growth resumed from a given mesh (docs/algorithm.md §7): the given triangles stay as they are
// and come first, every guarantee holds for the whole, a scan added to a mesh gives the topology
// of one run on all points, and bad meshes are refused with a reason.
#include "run_ipd.h"

#include <pcl_ipd/engine/reconstruct.h>
#include <support/mesh_checker.h>
#include <support/shapes.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <limits>
#include <numeric>
#include <ostream>
#include <string>

namespace pcl_ipd_test {
namespace {

// A first scan: the points above the plane at `share` of the height from the top, meshed alone,
// with its triangles in indices of the whole sample.
struct FirstScan {
  std::vector<int> ids; // sample indices of the scan's points
  Triangles triangles;  // in sample indices
};

// The height is along z, or along x for a flat shape (a plane has no top).
FirstScan meshTop(const Points& pts, double share, const pcl_ipd::Parameters& params = {}) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const int axis = hi.z() - lo.z() < 0.1 * (hi - lo).maxCoeff() ? 0 : 2;
  const double cut = hi[axis] - share * (hi[axis] - lo[axis]);
  FirstScan scan;
  Points part;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (pts[i][axis] > cut) {
      scan.ids.push_back(static_cast<int>(i));
      part.push_back(pts[i]);
    }
  const pcl_ipd::Result r = pcl_ipd::reconstructPoints(part, {}, params);
  for (const auto& t : r.triangles)
    scan.triangles.push_back({scan.ids[t[0]], scan.ids[t[1]], scan.ids[t[2]]});
  return scan;
}

bool startsWith(const Triangles& all, const Triangles& prefix) {
  return all.size() >= prefix.size() && std::equal(prefix.begin(), prefix.end(), all.begin());
}

struct Case {
  std::string name;
  Sampling sampling;
  double share; // of the height in the first scan
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name << " " << samplingName(c.sampling) << " top " << c.share;
}

std::string caseName(const ::testing::TestParamInfo<Case>& info) {
  return info.param.name + "_" + samplingName(info.param.sampling) + "_top" +
         std::to_string(static_cast<int>(info.param.share * 100));
}

std::vector<Case> cases() {
  std::vector<Case> out;
  // Not the thin slab: its first scan's mesh closes across the cut end, from face to face,
  // which is right for that scan alone, and stays so: the rest can only meet it there.
  for (const char* name :
       {"sphere", "torus", "genus2", "planeWithHole", "twoSpheres", "nonUniformSphere"})
    for (const Sampling s : {Sampling::BlueNoise, Sampling::Random})
      for (const double share : {0.3, 0.7}) out.push_back({name, s, share});
  return out;
}

Sample sampleOf(const std::string& name, Sampling sampling, std::size_t n, std::uint64_t seed) {
  for (const auto& [shape, make] : allSamplers(sampling))
    if (shape == name) return make(n, seed);
  ADD_FAILURE() << "no shape " << name;
  return {};
}

class Resume : public ::testing::TestWithParam<Case> {};

// A scan added to the mesh of the first: the first mesh is kept, the whole is a clean oriented
// manifold, and its topology is that of one run on all the points (genus and components; holes
// no more than one beyond it: where the scans meet, growth comes from two sides).
TEST_P(Resume, AddedScanKeepsTheMeshAndGetsTheTopologyOfOneRun) {
  const Case& c = GetParam();
  const Sample s = sampleOf(c.name, c.sampling, 12000, 7);
  const pcl_ipd::Result one = pcl_ipd::reconstructPoints(s.points, {}, {});
  const MeshReport whole = checkMesh(s.points, one.triangles, false);
  const FirstScan first = meshTop(s.points, c.share);
  ASSERT_GT(first.triangles.size(), 100u);

  const pcl_ipd::Result r = pcl_ipd::resumeFromMesh(s.points, {}, {first.triangles, false}, {});
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(startsWith(r.triangles, first.triangles));
  const MeshReport rep = checkMesh(s.points, r.triangles);
  EXPECT_TRUE(rep.isCleanManifold()) << rep.summary();
  EXPECT_EQ(rep.components, whole.components) << rep.summary() << "\none run: " << whole.summary();
  EXPECT_EQ(rep.genus(), whole.genus()) << rep.summary() << "\none run: " << whole.summary();
  EXPECT_LE(rep.boundary_loops, whole.boundary_loops + 1)
      << rep.summary() << "\none run: " << whole.summary();
  EXPECT_GE(rep.vertices_used, s.points.size() * 99 / 100);
  // Trusted, the run is made only where the mesh is open (resume_crop.h) when that is a small
  // part of the cloud: the same guarantees and topology, and the same result on every run.
  const pcl_ipd::Result again = pcl_ipd::resumeFromMesh(s.points, {}, {first.triangles, true}, {});
  ASSERT_TRUE(again.ok) << again.message;
  EXPECT_TRUE(startsWith(again.triangles, first.triangles));
  const MeshReport trusted = checkMesh(s.points, again.triangles);
  EXPECT_TRUE(trusted.isCleanManifold()) << trusted.summary();
  EXPECT_EQ(trusted.components, rep.components) << trusted.summary();
  EXPECT_EQ(trusted.genus(), rep.genus()) << trusted.summary();
  EXPECT_LE(trusted.boundary_loops, whole.boundary_loops + 1) << trusted.summary();
  EXPECT_EQ(again.boundary_loops.size(), trusted.boundary_loops);
  EXPECT_EQ(static_cast<std::size_t>(again.components), trusted.components);
  const std::size_t used = static_cast<std::size_t>(
      std::count_if(again.states.begin(), again.states.end(), [](pcl_ipd::PointState st) {
        return st == pcl_ipd::PointState::Fixed || st == pcl_ipd::PointState::Boundary;
      }));
  EXPECT_EQ(used, trusted.vertices_used);
  EXPECT_EQ(pcl_ipd::resumeFromMesh(s.points, {}, {first.triangles, true}, {}).triangles,
            again.triangles);
}

INSTANTIATE_TEST_SUITE_P(Shapes, Resume, ::testing::ValuesIn(cases()), caseName);

// Three scans in turn, each appended to the cloud and resumed from the mesh so far, give a
// closed sphere; each resumed run keeps everything the runs before it made.
TEST(Resume, SequenceOfScansClosesTheSurface) {
  const Sample s = sphere(20000, 3, 1.0, Eigen::Vector3d::Zero(), Sampling::Random);
  std::vector<int> order(s.points.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return s.points[a].z() > s.points[b].z(); });
  Points cloud;
  Triangles mesh;
  for (const double share : {0.4, 0.7, 1.0}) {
    const std::size_t upto = static_cast<std::size_t>(share * static_cast<double>(order.size()));
    while (cloud.size() < upto) cloud.push_back(s.points[order[cloud.size()]]);
    const pcl_ipd::Result r = pcl_ipd::resumeFromMesh(cloud, {}, {mesh, true}, {});
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_TRUE(startsWith(r.triangles, mesh));
    mesh = r.triangles;
    const MeshReport rep = checkMesh(cloud, mesh, false);
    EXPECT_TRUE(rep.isCleanManifold()) << rep.summary();
  }
  const MeshReport rep = checkMesh(cloud, mesh);
  EXPECT_TRUE(rep.isCleanManifold()) << rep.summary();
  EXPECT_EQ(rep.components, 1u) << rep.summary();
  EXPECT_LE(rep.boundary_loops, 1u) << rep.summary();
  EXPECT_EQ(rep.component_genus, std::vector<int>{0}) << rep.summary();
}

// A closed mesh given on all the points leaves nothing to do: the output is the mesh.
TEST(Resume, ClosedMeshOnAllPointsComesBackUnchanged) {
  const Sample s = sphere(5000, 2);
  const pcl_ipd::Result one = pcl_ipd::reconstructPoints(s.points, {}, {});
  ASSERT_EQ(checkMesh(s.points, one.triangles, false).boundary_loops, 0u);
  const pcl_ipd::Result r = pcl_ipd::resumeFromMesh(s.points, {}, {one.triangles, false}, {});
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.triangles, one.triangles);
  EXPECT_EQ(r.components, 1);
  for (const auto state : r.states) EXPECT_EQ(state, pcl_ipd::PointState::Fixed);
}

// A second scan of surface the mesh already holds adds nothing: its points are left free, and
// no fragments are made in the mesh's gaps from them.
TEST(Resume, PointsOnTheGivenMeshAreNotMeshedAgain) {
  const Sample s = sphere(6000, 9);
  const pcl_ipd::Result one = pcl_ipd::reconstructPoints(s.points, {}, {});
  ASSERT_EQ(checkMesh(s.points, one.triangles, false).boundary_loops, 0u);
  Points both = s.points;
  const Sample again = sphere(2000, 10, 1.0, Eigen::Vector3d::Zero(), Sampling::Random);
  both.insert(both.end(), again.points.begin(), again.points.end());
  const pcl_ipd::Result r = pcl_ipd::resumeFromMesh(both, {}, {one.triangles, true}, {});
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.triangles, one.triangles);
  std::size_t free_points = 0;
  for (std::size_t v = s.points.size(); v < both.size(); ++v)
    free_points += r.states[v] == pcl_ipd::PointState::Free;
  EXPECT_GT(free_points, 1900u);
  bool told = false;
  for (const auto& w : r.warnings)
    told = told || w.find("lie on the given mesh") != std::string::npos;
  EXPECT_TRUE(told);
}

// Holes in the given mesh are grown into and closed, but never by touching its triangles.
TEST(Resume, HolesOfTheGivenMeshAreFilledAroundItsTriangles) {
  const Sample s = sphere(8000, 4);
  const pcl_ipd::Result one = pcl_ipd::reconstructPoints(s.points, {}, {});
  // Every triangle with a vertex in one of three caps goes: three holes with free points.
  const Eigen::Vector3d caps[3] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                   -Eigen::Vector3d::UnitZ()};
  Triangles kept;
  for (const auto& t : one.triangles) {
    bool near = false;
    for (const int v : t)
      for (const auto& c : caps) near = near || (s.points[v] - c).norm() < 0.3;
    if (!near) kept.push_back(t);
  }
  const pcl_ipd::Result r = pcl_ipd::resumeFromMesh(s.points, {}, {kept, false}, {});
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(startsWith(r.triangles, kept));
  const MeshReport rep = checkMesh(s.points, r.triangles);
  EXPECT_TRUE(rep.isCleanManifold()) << rep.summary();
  EXPECT_EQ(rep.boundary_loops, 0u) << rep.summary();
  EXPECT_EQ(rep.component_genus, std::vector<int>{0}) << rep.summary();
}

// Finished points (GivenMesh::finished) get no new triangle: the rim of a hole made finished
// keeps the hole open, while the same mesh without them closes it; a finished point that is no
// vertex of the mesh is refused.
TEST(Resume, FinishedPointsGetNoNewTriangle) {
  const Sample s = sphere(8000, 4);
  const pcl_ipd::Result one = pcl_ipd::reconstructPoints(s.points, {}, {});
  Triangles kept;
  std::vector<char> in_cap(s.points.size(), 0);
  for (std::size_t v = 0; v < s.points.size(); ++v)
    in_cap[v] = (s.points[v] - Eigen::Vector3d::UnitX()).norm() < 0.3;
  for (const auto& t : one.triangles)
    if (!in_cap[t[0]] && !in_cap[t[1]] && !in_cap[t[2]]) kept.push_back(t);
  // The rim: vertices of kept triangles that lost one.
  std::vector<char> rim(s.points.size(), 0);
  for (const auto& t : one.triangles)
    if (in_cap[t[0]] || in_cap[t[1]] || in_cap[t[2]])
      for (const int v : t)
        if (!in_cap[v]) rim[v] = 1;
  std::vector<int> finished;
  for (std::size_t v = 0; v < rim.size(); ++v)
    if (rim[v]) finished.push_back(static_cast<int>(v));
  ASSERT_GT(finished.size(), 10u);

  const pcl_ipd::Result open = pcl_ipd::resumeFromMesh(s.points, {}, {kept, true, finished}, {});
  ASSERT_TRUE(open.ok) << open.message;
  EXPECT_TRUE(startsWith(open.triangles, kept));
  for (std::size_t t = kept.size(); t < open.triangles.size(); ++t)
    for (const int v : open.triangles[t]) EXPECT_FALSE(rim[v]) << "new triangle at finished " << v;
  const MeshReport rep = checkMesh(s.points, open.triangles);
  EXPECT_TRUE(rep.isCleanManifold()) << rep.summary();
  EXPECT_GE(rep.boundary_loops, 1u) << rep.summary();

  const pcl_ipd::Result closed = pcl_ipd::resumeFromMesh(s.points, {}, {kept, true}, {});
  EXPECT_EQ(checkMesh(s.points, closed.triangles).boundary_loops, 0u);

  const int free_point =
      static_cast<int>(std::find(in_cap.begin(), in_cap.end(), char{1}) - in_cap.begin());
  const pcl_ipd::Result bad =
      pcl_ipd::resumeFromMesh(s.points, {}, {kept, true, {finished[0], free_point}}, {});
  EXPECT_FALSE(bad.ok);
  EXPECT_TRUE(bad.triangles.empty());
  EXPECT_NE(bad.message.find("finished point 1"), std::string::npos) << bad.message;
}

// A cancelled resumed run still holds the given mesh, first, and a consistent partial mesh.
TEST(Resume, CancelKeepsTheGivenMesh) {
  const Sample s = sphere(30000, 5);
  const FirstScan first = meshTop(s.points, 0.2);
  pcl_ipd::EngineCallbacks cb;
  int growth_reports = 0;
  cb.progress = [&](const pcl_ipd::Progress& p) {
    return std::string(p.stage) != "growth" || ++growth_reports < 3;
  };
  const pcl_ipd::Result r = pcl_ipd::resumeFromMesh(s.points, {}, {first.triangles, false}, {}, cb);
  EXPECT_TRUE(r.cancelled);
  EXPECT_TRUE(startsWith(r.triangles, first.triangles));
  EXPECT_LT(r.triangles.size(), 2 * s.points.size() - 100);
  EXPECT_TRUE(checkMesh(s.points, r.triangles).isCleanManifold());
}

// Each way a given mesh can be broken is refused with a reason, and nothing is made.
TEST(Resume, BrokenMeshesAreRefusedWithAReason) {
  const Sample s = planeWithHole(3000, 6);
  const pcl_ipd::Result one = pcl_ipd::reconstructPoints(s.points, {}, {});
  ASSERT_GT(one.triangles.size(), 100u);
  const Triangles& good = one.triangles;
  const auto refused = [&](const Triangles& mesh, const std::string& why, const Points& pts) {
    const pcl_ipd::Result r = pcl_ipd::resumeFromMesh(pts, {}, {mesh, false}, {});
    EXPECT_FALSE(r.ok) << why;
    EXPECT_TRUE(r.triangles.empty()) << why;
    EXPECT_NE(r.message.find(why), std::string::npos) << "message: " << r.message;
    EXPECT_EQ(r.states.size(), pts.size());
  };
  const auto t0 = good[0];
  refused({{0, 1, static_cast<int>(s.points.size())}}, "out of range", s.points);
  refused({{0, 0, 1}}, "degenerate", s.points);
  Triangles flipped = good;
  std::swap(flipped[7][1], flipped[7][2]);
  refused(flipped, "oriented inconsistently", s.points);
  Triangles repeated = good;
  repeated.push_back(t0);
  refused(repeated, "not an oriented manifold", s.points);
  Triangles reversed = {t0, {t0[0], t0[2], t0[1]}};
  refused(reversed, "the other way round", s.points);
  // A third triangle on an inner edge (one that two triangles share), to a far point.
  int far = 0;
  for (int v = 0; v < static_cast<int>(s.points.size()); ++v)
    if ((s.points[v] - s.points[t0[0]]).norm() > (s.points[far] - s.points[t0[0]]).norm()) far = v;
  std::array<int, 2> inner{-1, -1};
  for (const auto& t : good)
    for (int e = 0; e < 3 && inner[0] < 0; ++e)
      for (const auto& u : good)
        for (int f = 0; f < 3; ++f)
          if (u[f] == t[(e + 1) % 3] && u[(f + 1) % 3] == t[e]) inner = {t[e], t[(e + 1) % 3]};
  ASSERT_GE(inner[0], 0);
  Triangles fin = good;
  fin.push_back({inner[1], inner[0], far});
  refused(fin, "more than two triangles", s.points);
  // Two triangles of one fan that share only its centre: a bowtie.
  std::vector<std::array<int, 3>> fan;
  for (int centre = 0; fan.size() < 5 && centre < static_cast<int>(s.points.size()); ++centre) {
    fan.clear();
    for (const auto& t : good)
      if (std::find(t.begin(), t.end(), centre) != t.end()) fan.push_back(t);
  }
  ASSERT_GE(fan.size(), 5u);
  const auto shareEdge = [](const std::array<int, 3>& a, const std::array<int, 3>& b) {
    int common = 0;
    for (const int x : a) common += std::count(b.begin(), b.end(), x);
    return common >= 2;
  };
  std::size_t other = 1;
  while (other < fan.size() && shareEdge(fan[0], fan[other])) ++other;
  ASSERT_LT(other, fan.size());
  refused({fan[0], fan[other]}, "two boundary arcs", s.points);
  // A triangle through the middle of the others.
  Triangles crossing = {good.begin(), good.begin() + 50};
  Eigen::Vector3d mid = Eigen::Vector3d::Zero();
  for (const int v : good[10]) mid += s.points[v] / 3.0;
  Points pts = s.points;
  const int n = static_cast<int>(pts.size());
  pts.push_back(mid + Eigen::Vector3d(0, 0, 0.05));
  pts.push_back(mid + Eigen::Vector3d(0.02, 0, -0.05));
  pts.push_back(mid + Eigen::Vector3d(-0.02, 0.01, -0.05));
  crossing.push_back({n, n + 1, n + 2});
  refused(crossing, "intersects", pts);
  // Two vertices of the mesh at the same place.
  Points copy = s.points;
  copy.push_back(copy[t0[1]]);
  refused({{t0[0], static_cast<int>(copy.size()) - 1, t0[2]}, {t0[0], t0[1], t0[2]}}, "copy", copy);
}

// The mesh's vertices win over copies of them: an exact copy at a lower index, and a near one,
// are dropped rather than the vertex.
TEST(Resume, MeshVerticesWinOverTheirCopies) {
  const Sample s = sphere(4000, 12);
  const pcl_ipd::Result one = pcl_ipd::reconstructPoints(s.points, {}, {});
  const int v = one.triangles[0][0];
  Points pts = {s.points[v], s.points[v] + Eigen::Vector3d::Constant(1e-9)};
  pts.insert(pts.end(), s.points.begin(), s.points.end());
  Triangles shifted = one.triangles;
  for (auto& t : shifted)
    for (int& x : t) x += 2;
  const pcl_ipd::Result r = pcl_ipd::resumeFromMesh(pts, {}, {shifted, false}, {});
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.triangles, shifted);
  EXPECT_EQ(r.states[0], pcl_ipd::PointState::None); // the exact copy
  EXPECT_EQ(r.states[1], pcl_ipd::PointState::None); // the near one
}

// Through pcl::ImprovedIPD: polygons index the input cloud, also with setIndices().
TEST(Resume, ImprovedIPDTakesInitialPolygonsInCloudIndices) {
  const Sample s = sphere(6000, 8);
  const auto cloud = toCloud(s.points);
  const Points pts = toPoints(*cloud);
  const FirstScan first = meshTop(pts, 0.5);
  // Points of the first scan kept, the others shifted by one, an unusable point in front.
  pcl::PointCloud<pcl::PointXYZ>::Ptr shifted(new pcl::PointCloud<pcl::PointXYZ>);
  shifted->push_back(pcl::PointXYZ(0.f, 0.f, std::numeric_limits<float>::quiet_NaN()));
  for (const auto& p : *cloud) shifted->push_back(p);
  pcl::IndicesPtr indices(new pcl::Indices(s.points.size()));
  std::iota(indices->begin(), indices->end(), 1);
  std::vector<pcl::Vertices> initial;
  for (const auto& t : first.triangles) {
    pcl::Vertices v;
    for (const int x : t) v.vertices.push_back(x + 1);
    initial.push_back(v);
  }
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  ipd.setInputCloud(shifted);
  ipd.setIndices(indices);
  ipd.setInitialPolygons(initial);
  pcl::PolygonMesh out;
  ipd.reconstruct(out);
  ASSERT_TRUE(ipd.getRunSummary().ok) << ipd.getRunSummary().message;
  ASSERT_GE(out.polygons.size(), initial.size());
  for (std::size_t t = 0; t < initial.size(); ++t)
    EXPECT_EQ(out.polygons[t].vertices, initial[t].vertices);
  const MeshReport rep = checkMesh(toPoints(*shifted), toTriangles(out.polygons));
  EXPECT_TRUE(rep.isCleanManifold()) << rep.summary();
  EXPECT_EQ(rep.boundary_loops, 0u) << rep.summary();

  // A polygon on a point with no coordinates, or outside the indices, or that is not a
  // triangle, is an error.
  std::vector<pcl::Vertices> bad = initial;
  bad[3].vertices[0] = 0;
  ipd.setInitialPolygons(bad);
  ipd.reconstruct(out);
  EXPECT_TRUE(out.polygons.empty());
  EXPECT_NE(ipd.getRunSummary().message.find("initial polygon 3"), std::string::npos)
      << ipd.getRunSummary().message;
  shifted->push_back(pcl::PointXYZ(5.f, 5.f, 5.f)); // finite, but not among the indices
  bad = initial;
  bad[4].vertices[1] = static_cast<pcl::index_t>(shifted->size() - 1);
  ipd.setInputCloud(shifted);
  ipd.setIndices(indices);
  ipd.setInitialPolygons(bad);
  ipd.reconstruct(out);
  EXPECT_TRUE(out.polygons.empty());
  EXPECT_NE(ipd.getRunSummary().message.find("initial polygon 4"), std::string::npos)
      << ipd.getRunSummary().message;
  bad = initial;
  bad[5].vertices.push_back(7);
  ipd.setInitialPolygons(bad);
  ipd.reconstruct(out);
  EXPECT_TRUE(out.polygons.empty());
  EXPECT_NE(ipd.getRunSummary().message.find("not a triangle"), std::string::npos);
  // An empty set starts afresh.
  ipd.setInitialPolygons({});
  ipd.reconstruct(out);
  EXPECT_TRUE(ipd.getRunSummary().ok);
  EXPECT_TRUE(checkMesh(toPoints(*shifted), toTriangles(out.polygons)).isCleanManifold());
}

} // namespace
} // namespace pcl_ipd_test
