// Tests of the test-support code itself: the mesh checker must accept known-good meshes and catch
// every defect class it claims to detect, the samplers must be deterministic and clean, and the
// readers must load the reference data.
#include "support/mesh_checker.h"
#include "support/mesh_io.h"
#include "support/shapes.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <string>

#ifndef PCL_IPD_TEST_DATA_DIR
#define PCL_IPD_TEST_DATA_DIR "test/data"
#endif

namespace pcl_ipd_test {
namespace {

using Vec3 = Eigen::Vector3d;

std::string dataPath(const std::string& name) {
  return std::string(PCL_IPD_TEST_DATA_DIR) + "/" + name;
}

// ---------------------------------------------------------------------------------------------
// Hand-made meshes

void octahedron(Points& p, Triangles& t) {
  p = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  t = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
}

void unitCube(Points& p, Triangles& t) {
  p.clear();
  for (int i = 0; i < 8; ++i) p.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  t.clear();
  for (const auto& q : quads) {
    t.push_back({q[0], q[1], q[2]});
    t.push_back({q[0], q[2], q[3]});
  }
}

// Octahedron |x|+|y|+|z| = k subdivided into 8 k^2 triangles, projected onto the unit sphere.
void subdividedSphere(int k, Points& p, Triangles& t) {
  std::map<std::array<int, 3>, int> index;
  auto vertex = [&](int a, int b, int c, const std::array<int, 3>& sign) {
    const std::array<int, 3> key = {sign[0] * a, sign[1] * b, sign[2] * c};
    const auto it = index.find(key);
    if (it != index.end()) return it->second;
    p.push_back(Vec3(key[0], key[1], key[2]).normalized());
    return index[key] = static_cast<int>(p.size()) - 1;
  };
  auto add = [&](int i, int j, int l) {
    const Vec3 n = (p[j] - p[i]).cross(p[l] - p[i]);
    if (n.dot(p[i] + p[j] + p[l]) > 0)
      t.push_back({i, j, l});
    else
      t.push_back({i, l, j});
  };
  for (int octant = 0; octant < 8; ++octant) {
    const std::array<int, 3> s = {octant & 1 ? -1 : 1, octant & 2 ? -1 : 1, octant & 4 ? -1 : 1};
    for (int a = 0; a < k; ++a)
      for (int b = 0; a + b < k; ++b) {
        const int c = k - a - b;
        add(vertex(a, b, c, s), vertex(a + 1, b, c - 1, s), vertex(a, b + 1, c - 1, s));
        if (a + b + 1 < k)
          add(vertex(a + 1, b, c - 1, s), vertex(a + 1, b + 1, c - 2, s),
              vertex(a, b + 1, c - 1, s));
      }
  }
}

// A (n x n) grid of unit squares at z = 0 with the middle square removed when n is odd.
void gridWithHole(int n, Points& p, Triangles& t) {
  p.clear(), t.clear();
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) p.emplace_back(i, j, 0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (n % 2 == 1 && i == n / 2 && j == n / 2) continue;
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      t.push_back({a, b, c});
      t.push_back({a, c, d});
    }
}

// Also checks that the verdict survives a rotation with a shift by 1e5, and a scale of 1e-6.
std::size_t intersections(const Points& p, const Triangles& t) {
  const std::size_t n = checkMesh(p, t).self_intersecting_pairs;
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).matrix();
  for (const auto& [scale, shift] :
       {std::pair(1.0, Vec3(1e5, -2e5, 3e5)), std::pair(1e-6, Vec3(0, 0, 0))}) {
    Points q;
    for (const Vec3& x : p) q.push_back(scale * (rot * x) + shift);
    EXPECT_EQ(checkMesh(q, t).self_intersecting_pairs, n) << "scale " << scale;
  }
  return n;
}

// ---------------------------------------------------------------------------------------------
// Clean meshes

TEST(MeshChecker, OctahedronAndCubeAreClean) {
  Points p;
  Triangles t;
  octahedron(p, t);
  MeshReport r = checkMesh(p, t);
  EXPECT_TRUE(r.isCleanManifold()) << r.summary();
  EXPECT_EQ(r.euler_characteristic, 2);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.boundary_loops, 0u);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.vertices_used, 6u);
  EXPECT_EQ(r.component_genus, std::vector<int>{0});
  EXPECT_NEAR(r.min_angle_deg, 60.0, 1e-9);
  EXPECT_EQ(outwardFraction(p, t, [](const Vec3& x) { return x; }), 1.0);

  unitCube(p, t);
  r = checkMesh(p, t);
  EXPECT_TRUE(r.isCleanManifold()) << r.summary();
  EXPECT_EQ(r.triangles, 12u);
  EXPECT_EQ(r.euler_characteristic, 2);
  EXPECT_EQ(r.boundary_loops, 0u);
  EXPECT_NEAR(r.min_angle_deg, 45.0, 1e-9);
  EXPECT_EQ(r.folded_edges, 0u);
  EXPECT_EQ(outwardFraction(p, t, [](const Vec3& x) { return Vec3(x - Vec3::Constant(0.5)); }),
            1.0);
}

TEST(MeshChecker, OctahedronFarFromOriginAndTinyIsClean) {
  Points base;
  Triangles t;
  octahedron(base, t);
  const std::pair<double, Vec3> transforms[] = {
      {1.0, Vec3::Constant(1e5)}, {1e-6, Vec3::Zero()}, {1e-6, Vec3(1e5, -2e5, 3e5)}};
  for (const auto& [scale, shift] : transforms) {
    Points p;
    for (const Vec3& x : base) p.push_back(scale * x + shift);
    const MeshReport r = checkMesh(p, t);
    EXPECT_TRUE(r.isCleanManifold()) << "scale " << scale << ": " << r.summary();
    EXPECT_EQ(r.euler_characteristic, 2);
  }
}

TEST(MeshChecker, OpenAndMultiComponentTopology) {
  Points p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  Triangles t = {{0, 1, 2}};
  MeshReport r = checkMesh(p, t);
  EXPECT_TRUE(r.isCleanManifold()) << r.summary();
  EXPECT_EQ(r.boundary_edges, 3u);
  EXPECT_EQ(r.boundary_loops, 1u);
  EXPECT_EQ(r.euler_characteristic, 1);
  EXPECT_EQ(r.component_genus, std::vector<int>{0});

  gridWithHole(3, p, t); // an annulus
  r = checkMesh(p, t);
  EXPECT_TRUE(r.isCleanManifold()) << r.summary();
  EXPECT_EQ(r.boundary_loops, 2u);
  EXPECT_EQ(r.euler_characteristic, 0);
  EXPECT_EQ(r.component_genus, std::vector<int>{0});

  octahedron(p, t); // two octahedra far apart
  const std::size_t n = p.size(), m = t.size();
  for (std::size_t i = 0; i < n; ++i) p.push_back(p[i] + Vec3(5, 0, 0));
  for (std::size_t i = 0; i < m; ++i)
    t.push_back({t[i][0] + int(n), t[i][1] + int(n), t[i][2] + int(n)});
  r = checkMesh(p, t);
  EXPECT_TRUE(r.isCleanManifold()) << r.summary();
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(r.euler_characteristic, 4);
  EXPECT_EQ(r.component_euler, (std::vector<long>{2, 2}));

  const MeshReport empty = checkMesh({}, {});
  EXPECT_EQ(empty.triangles, 0u);
  EXPECT_EQ(empty.components, 0u);
}

// ---------------------------------------------------------------------------------------------
// Topological defects

TEST(MeshChecker, DetectsNonManifoldEdge) {
  const Points p = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -0.5, 0.8}, {0.5, -0.5, -0.8}};
  const MeshReport r = checkMesh(p, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
  EXPECT_EQ(r.non_manifold_edges, 1u) << r.summary();
  EXPECT_EQ(r.self_intersecting_pairs, 0u);
  EXPECT_FALSE(r.isCleanManifold());
}

TEST(MeshChecker, DetectsBowtieVertex) {
  const Points p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0.5}, {-1, -1, 0.5}};
  const MeshReport r = checkMesh(p, {{0, 1, 2}, {0, 3, 4}});
  EXPECT_EQ(r.non_manifold_vertices, 1u) << r.summary();
  EXPECT_EQ(r.non_manifold_edges, 0u);
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(r.boundary_loops, 2u);
  EXPECT_EQ(r.self_intersecting_pairs, 0u);
  EXPECT_FALSE(r.isCleanManifold());
}

TEST(MeshChecker, DetectsFlippedTriangle) {
  Points p;
  Triangles t;
  octahedron(p, t);
  std::swap(t[3][1], t[3][2]);
  const MeshReport r = checkMesh(p, t);
  EXPECT_EQ(r.inconsistent_edges, 3u) << r.summary();
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.euler_characteristic, 2);
  EXPECT_FALSE(r.isCleanManifold());
}

TEST(MeshChecker, DetectsDuplicateTriangle) {
  Points p;
  Triangles t;
  octahedron(p, t);
  t.push_back({t[0][2], t[0][1], t[0][0]}); // same vertex set, other order
  const MeshReport r = checkMesh(p, t);
  EXPECT_EQ(r.duplicate_triangles, 1u) << r.summary();
  EXPECT_EQ(r.self_intersecting_pairs, 0u); // duplicates are not double-counted as intersections
  EXPECT_FALSE(r.isCleanManifold());
}

TEST(MeshChecker, DetectsDegenerateAndOutOfRange) {
  const Points p = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0.5, 1e-7, 0}};
  MeshReport r = checkMesh(p, {{0, 1, 2}, {0, 0, 1}});
  EXPECT_EQ(r.degenerate_triangles, 2u) << r.summary();
  EXPECT_EQ(r.min_angle_deg, 0.0);
  EXPECT_FALSE(r.isCleanManifold());

  r = checkMesh(p, {{0, 1, 3}}); // thin but with a real area
  EXPECT_EQ(r.degenerate_triangles, 0u) << r.summary();
  EXPECT_EQ(r.share_below_10deg, 1.0);

  const double inf = std::numeric_limits<double>::infinity();
  r = checkMesh({{0, 0, 0}, {1, 0, 0}, {inf, 0, 0}, {0, std::nan(""), 0}}, {{0, 1, 2}, {0, 1, 3}});
  EXPECT_EQ(r.degenerate_triangles, 2u) << r.summary();

  r = checkMesh(p, {{0, 1, 7}, {-1, 1, 2}, {0, 1, 3}});
  EXPECT_EQ(r.out_of_range_indices, 2u) << r.summary();
  EXPECT_EQ(r.vertices_used, 3u);
  EXPECT_FALSE(r.isCleanManifold());
}

// ---------------------------------------------------------------------------------------------
// Self-intersections

TEST(MeshChecker, IntersectionWithoutSharedVertex) {
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  auto count = [&](const Vec3& d, const Vec3& e, const Vec3& f) {
    return intersections({a, b, c, d, e, f}, {{0, 1, 2}, {3, 4, 5}});
  };
  EXPECT_EQ(count({0.5, 0.5, -1}, {0.6, 0.5, 1}, {0.5, 0.6, 1}), 1u); // piercing
  EXPECT_EQ(count({0.5, 0.5, 0}, {0.5, 0.5, 1}, {0.6, 0.5, 1}), 1u);  // vertex touches face
  EXPECT_EQ(count({1, -1, 0.5}, {1, 1, 0.5}, {1, 0, -0.5}),
            1u); // crossing, no vertex inside the other
  EXPECT_EQ(count({0.5, 0.5, 1e-6}, {0.5, 0.5, 1}, {0.6, 0.5, 1}), 0u); // near miss
  EXPECT_EQ(count({0.5, 0.5, 0}, {3, 0.5, 0}, {0.5, 3, 0}), 1u);        // coplanar overlap
  EXPECT_EQ(count({1.1, 1.1, 0}, {2, 1.1, 0}, {1.1, 2, 0}), 0u);        // coplanar, boxes overlap
  EXPECT_EQ(count({1, 1, 0}, {2, 2, 0}, {1, 2, 0}), 1u);                // coplanar, vertex on edge
  EXPECT_EQ(count({3, 3, -1}, {4, 3, 1}, {3, 4, 1}), 0u);               // far apart
}

TEST(MeshChecker, IntersectionWithSharedVertex) {
  const Vec3 v(0, 0, 0), a(2, -1, 0), b(2, 1, 0);
  auto count = [&](const Vec3& d, const Vec3& e) {
    return intersections({v, a, b, d, e}, {{0, 1, 2}, {0, 3, 4}});
  };
  EXPECT_EQ(count({2, 0, -1}, {2, 0, 1}), 1u);   // pierce each other along the x axis
  EXPECT_EQ(count({-2, 0, -1}, {-2, 0, 1}), 0u); // the common line leaves them on opposite sides
  EXPECT_EQ(count({1, 2, -1}, {1, 2, 1}), 0u);   // the common line misses the first triangle
  EXPECT_EQ(count({1, 0, 0}, {1, 0, 1}), 1u);    // an edge from v runs inside the other triangle
  EXPECT_EQ(count({2, 0.5, 0}, {1, 2, 0}), 1u);  // coplanar, sectors overlap
  EXPECT_EQ(count({1, 2, 0}, {0, 2, 0}), 0u);    // coplanar, sectors disjoint
  EXPECT_EQ(count({1, 0.5, 0}, {0, 2, 0}), 1u);  // coplanar, edges overlap along a common ray
  EXPECT_EQ(count({-2, -1, 0}, {-2, 1, 0}), 0u); // coplanar bowtie
}

TEST(MeshChecker, IntersectionWithSharedEdge) {
  const Points base = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}};
  const Triangles t = {{0, 1, 2}, {1, 0, 3}}; // consistently oriented
  auto check = [&](const Vec3& apex, std::size_t crossing, std::size_t folded) {
    Points p = base;
    p.push_back(apex);
    const MeshReport r = checkMesh(p, t);
    EXPECT_EQ(intersections(p, t), crossing) << r.summary();
    EXPECT_EQ(r.folded_edges, folded) << r.summary();
    EXPECT_EQ(r.inconsistent_edges, 0u);
  };
  check({0.3, 0.8, 0}, 1, 1);    // folded flat onto the first triangle
  check({0.5, -1, 0}, 0, 0);     // flat continuation
  check({0.3, 0.8, 0.01}, 0, 1); // almost folded: the two only touch along the edge
}

TEST(MeshChecker, PerformanceOnHundredThousandTriangles) {
  Points p;
  Triangles t;
  subdividedSphere(112, p, t);
  ASSERT_EQ(t.size(), 8u * 112 * 112);
  const auto start = std::chrono::steady_clock::now();
  const MeshReport r = checkMesh(p, t);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("checkMesh on %zu triangles: %.3f s\n", t.size(), seconds);
  EXPECT_TRUE(r.isCleanManifold()) << r.summary();
  EXPECT_EQ(r.euler_characteristic, 2);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(outwardFraction(p, t, [](const Vec3& x) { return x; }), 1.0);

  // A dent pushed through the opposite side must be found among all those pairs.
  Points dented = p;
  for (Vec3& x : dented)
    if (x.z() > 0.999) x.z() = -1.2 + (1.0 - x.z());
  EXPECT_GT(checkMesh(dented, t).self_intersecting_pairs, 0u);
}

// ---------------------------------------------------------------------------------------------
// Reference data

MeshReport checkFile(const std::string& name, bool ply = false) {
  Points p;
  Triangles t;
  const bool ok = ply ? readPLY(dataPath(name), p, t) : readOFF(dataPath(name), p, t);
  EXPECT_TRUE(ok) << dataPath(name);
  const MeshReport r = checkMesh(p, t);
  std::printf("%s: %s\n", name.c_str(), r.summary().c_str());
  return r;
}

TEST(MeshData, LibiglMeshesHaveTheirKnownTopology) {
  const struct {
    const char* file;
    std::size_t loops;
    int genus;
    std::size_t intersections;
  } cases[] = {{"bunny.off", 0, 0, 0},
               {"3holes.off", 0, 3, 0},
               {"fertility.off", 0, 4, 0},
               // camelhead.off really has a small tangle around vertex 901 (near the boundary):
               // triangle 10763 crosses three triangles of the fan of 901, and two pairs sharing a
               // vertex cross as well. Verified independently with exact rational arithmetic.
               {"camelhead.off", 1, 0, 5},
               {"fandisk.off", 0, 0, 0}};
  for (const auto& c : cases) {
    const MeshReport r = checkFile(c.file);
    EXPECT_EQ(r.isCleanManifold(), c.intersections == 0) << c.file;
    EXPECT_EQ(r.components, 1u) << c.file;
    EXPECT_EQ(r.boundary_loops, c.loops) << c.file;
    EXPECT_EQ(r.component_genus, std::vector<int>{c.genus}) << c.file;
    EXPECT_EQ(r.euler_characteristic, 2 - 2 * c.genus - static_cast<long>(c.loops)) << c.file;
    EXPECT_EQ(r.self_intersecting_pairs, c.intersections) << c.file;
    EXPECT_EQ(r.degenerate_triangles + r.duplicate_triangles + r.non_manifold_edges +
                  r.non_manifold_vertices + r.inconsistent_edges,
              0u)
        << c.file;
  }
}

// The decimated zipper bunnies are NOT clean meshes: the Stanford README warns that the crude
// decimation "does not necessarily preserve mesh topology". They contain oppositely oriented
// duplicate faces (zero-volume fins, hence the non-manifold and inconsistent edges), a few open
// boundaries and a few crossing pairs. All numbers below were confirmed by an independent script
// with exact rational arithmetic; they pin the reader and the checker to the real file contents.
TEST(MeshData, StanfordBunnyPlyFilesHaveKnownDefects) {
  const struct {
    const char* file;
    std::size_t vertices, faces, components, duplicates, non_manifold_edges, boundary_edges,
        non_manifold_vertices, intersections;
    long chi;
  } cases[] = {{"bun_zipper_res3.ply", 1887, 3851, 1, 83, 141, 60, 4, 4, 77},
               {"bun_zipper_res4.ply", 453, 948, 2, 40, 70, 26, 4, 2, 38}};
  for (const auto& c : cases) {
    const MeshReport r = checkFile(c.file, true);
    EXPECT_EQ(r.vertices_used, c.vertices) << c.file;
    EXPECT_EQ(r.triangles, c.faces) << c.file;
    EXPECT_EQ(r.components, c.components) << c.file;
    EXPECT_EQ(r.duplicate_triangles, c.duplicates) << c.file;
    EXPECT_EQ(r.non_manifold_edges, c.non_manifold_edges) << c.file;
    EXPECT_EQ(r.boundary_edges, c.boundary_edges) << c.file;
    EXPECT_EQ(r.non_manifold_vertices, c.non_manifold_vertices) << c.file;
    EXPECT_EQ(r.self_intersecting_pairs, c.intersections) << c.file;
    EXPECT_EQ(r.euler_characteristic, c.chi) << c.file;
    EXPECT_EQ(r.degenerate_triangles + r.out_of_range_indices, 0u) << c.file;
  }
}

// ---------------------------------------------------------------------------------------------
// Readers

std::string writeTemp(const std::string& name, const std::string& content) {
  const std::string path = ::testing::TempDir() + "pcl_ipd_support_" + name;
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

template <class T> void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

TEST(MeshIO, ReadsOffWithCommentsAndPolygons) {
  Points p;
  Triangles t;
  ASSERT_TRUE(readOFF(writeTemp("quad.off", "OFF # a quad and a triangle\n5 2 0\n0 0 0\n1 0 0\n"
                                            "1 1 0\n0 1 0\n# comment\n2 2 0\n4 0 1 2 3\n"
                                            "3 1 4 2 255 0 0\n"),
                      p, t));
  EXPECT_EQ(p.size(), 5u);
  EXPECT_EQ(t, (Triangles{{0, 1, 2}, {0, 2, 3}, {1, 4, 2}}));
  EXPECT_EQ(p[4], Vec3(2, 2, 0));
}

TEST(MeshIO, ReadsAsciiAndBinaryPly) {
  const std::string header_tail = "element face 2\nproperty list uchar int vertex_indices\n"
                                  "end_header\n";
  Points p;
  Triangles t;
  ASSERT_TRUE(readPLY(writeTemp("a.ply", "ply\nformat ascii 1.0\ncomment x\nelement vertex 4\n"
                                         "property float confidence\nproperty float z\n"
                                         "property float y\nproperty float x\n" +
                                             header_tail +
                                             "9 0 0 0\n9 0 0 1\n9 0 1 1\n9 3 1 0\n"
                                             "3 0 1 2\n4 0 1 2 3\n"),
                      p, t));
  EXPECT_EQ(p.size(), 4u);
  EXPECT_EQ(p[3], Vec3(0, 1, 3)); // property order z, y, x in the file
  EXPECT_EQ(t, (Triangles{{0, 1, 2}, {0, 1, 2}, {0, 2, 3}}));

  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
                    "property uchar red\nproperty double y\nproperty double z\n"
                    "element face 1\nproperty list int uint vertex_index\nend_header\n";
  for (int i = 0; i < 3; ++i) {
    put(bin, double(i)), put(bin, std::uint8_t(7)), put(bin, 0.5 * i), put(bin, -1.0 * i);
  }
  put(bin, std::int32_t(3)), put(bin, std::uint32_t(2)), put(bin, std::uint32_t(1)),
      put(bin, std::uint32_t(0));
  ASSERT_TRUE(readPLY(writeTemp("b.ply", bin), p, t));
  EXPECT_EQ(p.size(), 3u);
  EXPECT_EQ(p[2], Vec3(2, 1, -2));
  EXPECT_EQ(t, (Triangles{{2, 1, 0}}));
  // Cut off in the middle of the face list.
  EXPECT_FALSE(readPLY(writeTemp("c.ply", bin.substr(0, bin.size() - 2)), p, t));
  EXPECT_TRUE(p.empty() && t.empty());
}

TEST(MeshIO, RejectsMissingAndMalformedFiles) {
  Points p;
  Triangles t;
  EXPECT_FALSE(readOFF(dataPath("does_not_exist.off"), p, t));
  EXPECT_FALSE(readPLY(dataPath("does_not_exist.ply"), p, t));
  const char* bad_off[] = {"",
                           "OFF\n",
                           "OFF\n3 1\n0 0 0\n1 0 0\n",
                           "OFF\n2 1 0\n0 0 0\n1 0 0\n",
                           "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
                           "PLY\n1 0 0\n0 0 0\n",
                           "OFF\n-1 0 0\n",
                           "OFF\n1 0 0\n0 x 0\n"};
  for (const char* s : bad_off) EXPECT_FALSE(readOFF(writeTemp("bad.off", s), p, t)) << s;
  const std::string xyz =
      "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string ascii = "ply\nformat ascii 1.0\n", face = "element face 1\nproperty list ";
  const std::string bad_ply[] = {
      "",
      "ply\n",
      ascii + xyz, // no end_header
      ascii + "element vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n", // no z
      ascii + xyz + "end_header\n1 2\n",                                               // short data
      "ply\nformat binary_little_endian 1.0\n" + xyz + "end_header\n1234\n",           // short data
      ascii + xyz + face + "uchar int vertex_indices\nend_header\n0 0 0\n3 0 0.5 0\n", // index
      ascii + xyz + face + "uchar int colours\nend_header\n0 0 0\n3 0 0 0\n",          // no indices
      ascii + "element vertex 1\nproperty quad x\nend_header\n0\n",                    // bad type
      "ply\nformat ascii_v2 1.0\n" + xyz + "end_header\n0 0 0\n"};                     // bad format
  for (const std::string& s : bad_ply) EXPECT_FALSE(readPLY(writeTemp("bad.ply", s), p, t)) << s;
}

// ---------------------------------------------------------------------------------------------
// Samplers

const std::map<std::string, Sampler>& samplers() {
  static const std::map<std::string, Sampler> all(allSamplers().begin(), allSamplers().end());
  return all;
}

// Smallest distance between points whose normals are nearly opposite (across a tube, a hole or a
// gap). Nearly: on a tube of radius r, normals 120 degrees apart are only 1.73 r apart.
double thinnestPart(const Sample& s) {
  double best = std::numeric_limits<double>::infinity();
  std::vector<Vec3> normals;
  for (const Vec3& p : s.points) normals.push_back(s.outward(p));
  for (std::size_t i = 0; i < s.points.size(); ++i)
    for (std::size_t j = i + 1; j < s.points.size(); ++j)
      if (normals[i].dot(normals[j]) < -0.95)
        best = std::min(best, (s.points[i] - s.points[j]).norm());
  return best;
}

TEST(Shapes, CountDeterminismAndCleanliness) {
  for (const auto& [name, sample] : samplers())
    for (std::size_t n : {500u, 3000u}) {
      const Sample a = sample(n, 42), b = sample(n, 42), c = sample(n, 43);
      const double mean = meanSpacing(a.points), min = minSpacing(a.points);
      std::printf("%-16s n=%5zu got %5zu  spacing mean %.4f min/mean %.3f\n", name.c_str(), n,
                  a.points.size(), mean, min / mean);
      EXPECT_EQ(a.name, name);
      EXPECT_NEAR(double(a.points.size()), double(n), 0.15 * n) << name;
      EXPECT_EQ(a.points, b.points) << name;
      EXPECT_NE(a.points, c.points) << name;
      EXPECT_GE(min, 0.5 * mean) << name;
      for (const Vec3& p : a.points) ASSERT_NEAR(a.outward(p).norm(), 1.0, 1e-9) << name;
    }
}

TEST(Shapes, PointsLieOnTheAnalyticSurface) {
  for (const Vec3& p : sphere(2000, 1, 2.5, Vec3(1, 2, 3)).points)
    ASSERT_NEAR((p - Vec3(1, 2, 3)).norm(), 2.5, 1e-6 * 2.5);
  for (const Vec3& p : torus(2000, 1, 1.5, 0.5).points)
    ASSERT_NEAR(std::hypot(std::hypot(p.x(), p.y()) - 1.5, p.z()), 0.5, 1e-6 * 0.5);
  const Sample plane = planeWithHole(2000, 1);
  EXPECT_FALSE(plane.closed);
  for (const Vec3& p : plane.points) {
    ASSERT_EQ(p.z(), 0.0);
    ASSERT_GE(p.head<2>().norm(), 0.35 - 1e-12);
    ASSERT_LE(p.head<2>().lpNorm<Eigen::Infinity>(), 1.0);
  }
  for (const Vec3& p : cube(2000, 1, 2.0).points)
    ASSERT_NEAR(p.lpNorm<Eigen::Infinity>(), 1.0, 1e-12);
}

TEST(Shapes, FeatureSizesInSpacings) {
  for (const char* name : {"genus2", "genus3"}) {
    const Sample s = samplers().at(name)(3000, 7);
    const double thickness = thinnestPart(s) / meanSpacing(s.points);
    std::printf("%s: thinnest part %.2f spacings\n", name, thickness);
    EXPECT_GE(thickness, 8.0) << name;
  }
  const Sample slab = thinSlab(3000, 7), two = twoSpheres(3000, 7);
  double half_thickness = 0;
  for (const Vec3& p : slab.points) half_thickness = std::max(half_thickness, std::abs(p.z()));
  const double slab_gap = 2.0 * half_thickness / meanSpacing(slab.points);
  const double sphere_gap = thinnestPart(two) / meanSpacing(two.points);
  std::printf("thinSlab gap %.2f spacings, twoSpheres gap %.2f spacings\n", slab_gap, sphere_gap);
  EXPECT_NEAR(slab_gap, 4.0, 0.4);
  EXPECT_NEAR(sphere_gap, 3.0, 0.3);
  EXPECT_EQ(two.components, 2);
  EXPECT_EQ(genus3(500, 1).genus, 3);
}

TEST(Shapes, NonUniformDensityRatio) {
  const Sample s = nonUniformSphere(4000, 3);
  std::size_t south = 0, north = 0; // caps of equal area
  for (const Vec3& p : s.points) south += p.z()<-0.8, north += p.z()> 0.8;
  const double ratio = double(south) / double(north);
  std::printf("nonUniformSphere density ratio between the caps: %.2f\n", ratio);
  EXPECT_GT(ratio, 2.5); // the caps average over part of the factor 4
  EXPECT_LT(ratio, 4.5);
}

TEST(Shapes, DistanceVanishesOnTheSurfaceAndGrowsAlongTheNormal) {
  for (const auto& [name, sampler] : samplers()) {
    const Sample s = sampler(2000, 11);
    ASSERT_TRUE(s.distance) << name;
    const double step = 0.5 * meanSpacing(s.points);
    // The blended tori's distance is first-order only, and only in the blend regions.
    const double rel = name.rfind("genus", 0) == 0 ? 0.05 : 1e-9;
    for (const Vec3& p : s.points) {
      ASSERT_LT(s.distance(p), 1e-9) << name;
      ASSERT_NEAR(s.distance(p + step * s.outward(p)), step, rel * step) << name;
    }
  }
  EXPECT_NEAR(sphere(500, 1, 2.0, Vec3(1, 0, 0)).distance(Vec3(1, 0, 5)), 3.0, 1e-12);
  EXPECT_NEAR(sphere(500, 1).distance(Vec3::Zero()), 1.0, 1e-12);
  const Sample box = cube(500, 1);
  EXPECT_NEAR(box.distance(Vec3(1, 1, 0)), std::sqrt(0.5), 1e-12); // nearest: the edge x = y = 0.5
  EXPECT_NEAR(box.distance(Vec3(0.1, 0, 0)), 0.4, 1e-12);          // inside: nearest face
  const Sample plane = planeWithHole(500, 1);
  EXPECT_NEAR(plane.distance(Vec3(0, 0, 0)), 0.35, 1e-12); // hole centre: the rim
  EXPECT_NEAR(plane.distance(Vec3(2, 0.5, 1)), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(torus(500, 1).distance(Vec3::Zero()), 0.6, 1e-12); // R - r from the axis
  // Noise moves the points, not the surface.
  Sample noisy = sphere(1000, 4);
  addNoise(noisy, 0.5, 2);
  double max_distance = 0;
  for (const Vec3& p : noisy.points) max_distance = std::max(max_distance, noisy.distance(p));
  EXPECT_GT(max_distance, 0.5 * meanSpacing(noisy.points));
}

TEST(Shapes, NoiseMovesAlongTheNormal) {
  Sample s = sphere(3000, 5);
  const double spacing = meanSpacing(s.points);
  addNoise(s, 0.2, 9);
  double sum2 = 0;
  for (const Vec3& p : s.points) sum2 += (p.norm() - 1.0) * (p.norm() - 1.0);
  const double sigma = std::sqrt(sum2 / s.points.size());
  EXPECT_NEAR(sigma / spacing, 0.2, 0.02);
  Sample again = sphere(3000, 5);
  addNoise(again, 0.2, 9);
  EXPECT_EQ(again.points, s.points);
}

} // namespace
} // namespace pcl_ipd_test
