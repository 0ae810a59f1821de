// Unit tests of the engine's geometric building blocks: the open influence region (eqs. 1-4),
// the energies (E0, eq. 8), the triangle conflict predicate and the neighbourhood preparation.
#include "engine/energy.h"
#include "engine/influence_region.h"
#include "engine/integrity.h"
#include "engine/mesh_state.h"
#include "engine/neighbourhood.h"

#include <pcl_ipd/engine/nearest_neighbours.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace pcl_ipd {
namespace detail {
namespace {

using Vec = Eigen::Vector3d;

// algorithm.md §6.2: Pi = 0, Pj = x, old triangle (Pj, Pi, Pk) below the edge, N = +z.
struct RegionFixture : ::testing::Test {
  std::vector<Vec> pos{Vec(0, 0, 0), Vec(1, 0, 0), Vec(0.5, -1, 0), Vec(-0.5, 1, 0), Vec(-1, 0, 0)};
  MeshState mesh{5};
  std::vector<std::pair<int, int>> front;
  void SetUp() override { mesh.addTriangle({1, 0, 2}, Vec::UnitZ(), front); }
  InfluenceRegion region(double cos_fold = 0) const {
    return buildRegion(mesh, pos, 0, 1, Vec::UnitZ(), M_PI / 4, cos_fold);
  }
};

TEST_F(RegionFixture, FacesMatchThePaperEquations) {
  const InfluenceRegion r = region();
  EXPECT_TRUE(r.n1.isApprox(Vec(0, 1, 0)));
  EXPECT_TRUE(r.n2.isApprox(Vec(1, 1, 0).normalized()));
  EXPECT_TRUE(r.n3.isApprox(Vec(-1, 1, 0).normalized()));
}

TEST_F(RegionFixture, OpenRegionFlaresOutward) {
  const InfluenceRegion r = region();
  EXPECT_TRUE(r.contains(Vec(0.5, 0.1, 0))); // just in front of the edge
  EXPECT_TRUE(r.contains(Vec(-0.5, 1, 0)));  // base angle 117 degrees < 135
  EXPECT_TRUE(r.contains(Vec(2, 1.5, 0)));
  EXPECT_TRUE(r.contains(Vec(0.5, 0.5, 5))); // open along the normal
  EXPECT_FALSE(r.contains(Vec(-1.5, 1, 0))); // 146 degrees
  EXPECT_FALSE(r.contains(Vec(2.5, 1, 0)));
  EXPECT_FALSE(r.contains(Vec(0.5, -0.1, 0))); // behind the edge
  EXPECT_FALSE(r.contains(Vec(0.5, 0, 0)));    // on the edge's line (F1 is strict)
}

TEST_F(RegionFixture, FoldLimitWidensF1IntoAWedge) {
  const Vec below(0.5, 0.0, -1.0); // straight down from the edge: a 90-degree crease
  EXPECT_FALSE(region().contains(below));
  EXPECT_TRUE(region(std::cos(100 * M_PI / 180)).contains(below));
  EXPECT_FALSE(region(std::cos(100 * M_PI / 180)).contains(Vec(0.5, -0.5, -1.0))); // 117
  EXPECT_FALSE(region(std::cos(60 * M_PI / 180)).contains(Vec(0.5, 0.5, -1.0)));   // 63
  EXPECT_TRUE(region(std::cos(60 * M_PI / 180)).contains(Vec(0.5, 1.0, 0.5)));     // 27
}

TEST_F(RegionFixture, ThetaZeroIsAHalfStrip) {
  const InfluenceRegion r = buildRegion(mesh, pos, 0, 1, Vec::UnitZ(), 0.0, 0.0);
  EXPECT_TRUE(r.contains(Vec(0.5, 3, 0)));
  EXPECT_FALSE(r.contains(Vec(-0.1, 3, 0)));
  EXPECT_FALSE(r.contains(Vec(1.1, 3, 0)));
}

TEST_F(RegionFixture, RenewalThroughAnIncidentEdge) {
  // An edge Pi-Ph inside F2 (eq. 4): the region now ends at Ph, which itself stays admissible.
  mesh.addTriangle({3, 0, 4}, Vec::UnitZ(), front);
  const InfluenceRegion r = region();
  EXPECT_TRUE(r.n2.isApprox(Vec(1, 0.5, 0).normalized()));
  EXPECT_TRUE(r.contains(pos[3]));
  EXPECT_TRUE(r.contains(Vec(-0.4, 1, 0)));
  EXPECT_FALSE(r.contains(Vec(-1, 1, 0))); // was on the unrenewed F2, now beyond Ph
}

TEST(Energy, SeedEnergyIsPositiveWhenPQIsTheNearestPair) {
  const Vec p(0, 0, 0), q(1, 0, 0);
  for (double x = -1; x <= 2; x += 0.25)
    for (double y = 1.0; y <= 3; y += 0.5) {
      const Vec r(x, y, 0);
      if ((r - p).norm() < 1 || (r - q).norm() < 1) continue;
      EXPECT_GT(seedEnergy(p, q, r), 0) << x << " " << y;
    }
  // Larger angle at R and shorter sides both lower E0.
  EXPECT_LT(seedEnergy(p, q, Vec(0.5, 0.87, 0)), seedEnergy(p, q, Vec(0.5, 2, 0)));
  EXPECT_TRUE(std::isinf(seedEnergy(p, q, Vec(2, 0, 0))));
}

TEST(Energy, LiteralEnergyOnThe120DegreeArc) {
  // Paper eq. (8) on the arc: E' = -3.85 at its midpoint, and the literal form prefers the
  // skinnier triangle nearer an endpoint, while the half-angle form keeps "minimum length".
  const Vec pi(0, 0, 0), pj(1, 0, 0);
  const double radius = 1.0 / (2 * std::sin(2 * M_PI / 3));
  const Vec centre(0.5, -radius * 0.5, 0);
  const Vec mid = centre + Vec(0, radius, 0);
  const double a = M_PI / 2 - 0.5;
  const Vec near = centre + radius * Vec(std::cos(a), std::sin(a), 0);
  EXPECT_NEAR(candidateEnergy(pi, pj, mid, EnergyMode::Literal), -3.849, 1e-3);
  EXPECT_LT(candidateEnergy(pi, pj, near, EnergyMode::Literal),
            candidateEnergy(pi, pj, mid, EnergyMode::Literal));
  EXPECT_GT(candidateEnergy(pi, pj, mid, EnergyMode::HalfAngle), 0);
  EXPECT_LT(candidateEnergy(pi, pj, mid, EnergyMode::HalfAngle),
            candidateEnergy(pi, pj, near, EnergyMode::HalfAngle));
}

TEST(Energy, EquilateralBeatsObtuseFarCandidate) {
  const Vec pi(0, 0, 0), pj(1, 0, 0);
  for (EnergyMode m : {EnergyMode::Literal, EnergyMode::HalfAngle})
    EXPECT_LT(candidateEnergy(pi, pj, Vec(0.5, 0.866, 0), m),
              candidateEnergy(pi, pj, Vec(0.5, 3, 0), m));
}

TEST(Energy, MinimumAngle) {
  EXPECT_NEAR(sinMinAngle(Vec(0, 0, 0), Vec(1, 0, 0), Vec(0.5, std::sqrt(0.75), 0)),
              std::sin(M_PI / 3), 1e-12);
  EXPECT_NEAR(sinMinAngle(Vec(0, 0, 0), Vec(1, 0, 0), Vec(0, 1, 0)), std::sin(M_PI / 4), 1e-12);
  EXPECT_EQ(sinMinAngle(Vec(0, 0, 0), Vec(1, 0, 0), Vec(2, 0, 0)), 0.0);
}

IndexedTriangle tri(int a, int b, int c, const Vec& pa, const Vec& pb, const Vec& pc,
                    double scale = 1, const Vec& offset = Vec::Zero()) {
  return {{a, b, c}, {pa * scale + offset, pb * scale + offset, pc * scale + offset}};
}

// Each case at unit scale, far from the origin and at a micro scale: the predicates use only
// relative tolerances.
class Conflict : public ::testing::TestWithParam<std::pair<double, double>> {
protected:
  IndexedTriangle t(int a, int b, int c, const Vec& pa, const Vec& pb, const Vec& pc) const {
    return tri(a, b, c, pa, pb, pc, GetParam().first, Vec::Constant(GetParam().second));
  }
};

TEST_P(Conflict, DisjointAndPiercing) {
  const auto base = t(0, 1, 2, Vec(0, 0, 0), Vec(1, 0, 0), Vec(0, 1, 0));
  EXPECT_FALSE(trianglesConflict(base, t(3, 4, 5, Vec(0, 0, 1), Vec(1, 0, 1), Vec(0, 1, 1))));
  EXPECT_TRUE(
      trianglesConflict(base, t(3, 4, 5, Vec(0.2, 0.2, -1), Vec(0.3, 0.2, 1), Vec(0.2, 0.3, 1))));
  // Coplanar overlap without shared vertices.
  EXPECT_TRUE(
      trianglesConflict(base, t(3, 4, 5, Vec(0.1, 0.1, 0), Vec(2, 0.1, 0), Vec(0.1, 2, 0))));
}

TEST_P(Conflict, SharedEdge) {
  const auto base = t(0, 1, 2, Vec(0, 0, 0), Vec(1, 0, 0), Vec(0, 1, 0));
  EXPECT_FALSE(trianglesConflict(base, t(1, 0, 3, Vec(1, 0, 0), Vec(0, 0, 0), Vec(0.5, -1, 0))));
  EXPECT_FALSE(trianglesConflict(base, t(1, 0, 3, Vec(1, 0, 0), Vec(0, 0, 0), Vec(0.5, 0.3, 1))));
  // Folded onto each other in the same plane.
  EXPECT_TRUE(trianglesConflict(base, t(1, 0, 3, Vec(1, 0, 0), Vec(0, 0, 0), Vec(0.5, 0.3, 0))));
}

TEST_P(Conflict, SharedVertex) {
  const auto base = t(0, 1, 2, Vec(0, 0, 0), Vec(1, 0, 0), Vec(0, 1, 0));
  // A neighbouring sector in the same plane, and one tilted out of it.
  EXPECT_FALSE(trianglesConflict(base, t(0, 3, 4, Vec(0, 0, 0), Vec(-1, 1, 0), Vec(-1, 0, 0))));
  EXPECT_FALSE(trianglesConflict(base, t(0, 3, 4, Vec(0, 0, 0), Vec(1, 1, 1), Vec(0, 1, 2))));
  // Overlapping sectors.
  EXPECT_TRUE(trianglesConflict(base, t(0, 3, 4, Vec(0, 0, 0), Vec(1, 1, 0), Vec(-1, 1, 0))));
  // The far edge of one pierces the other.
  EXPECT_TRUE(
      trianglesConflict(base, t(0, 3, 4, Vec(0, 0, 0), Vec(0.3, 0.3, -1), Vec(0.3, 0.3, 1))));
  // An edge from the shared vertex runs inside the other triangle.
  EXPECT_TRUE(
      trianglesConflict(base, t(0, 3, 4, Vec(0, 0, 0), Vec(0.3, 0.3, 0), Vec(0.3, 0.3, 1))));
}

// Coplanar neighbours (a flat face, as on a cube or a wall): told apart by an edge's plane when
// clear of each other, by the exact tests when they touch.
TEST_P(Conflict, CoplanarNeighbours) {
  const auto base = t(0, 1, 2, Vec(0, 0, 0), Vec(1, 0, 0), Vec(0, 1, 0));
  // Across an edge with a gap, with none (along the edge's line), and with a gap below the
  // tolerance, which counts as touching.
  EXPECT_FALSE(
      trianglesConflict(base, t(3, 4, 5, Vec(0.2, -1e-3, 0), Vec(0.8, -1e-3, 0), Vec(0.5, -1, 0))));
  EXPECT_TRUE(trianglesConflict(base, t(3, 4, 5, Vec(0.2, 0, 0), Vec(0.8, 0, 0), Vec(0.5, -1, 0))));
  EXPECT_TRUE(trianglesConflict(
      base, t(3, 4, 5, Vec(0.2, -1e-13, 0), Vec(0.8, -1e-13, 0), Vec(0.5, -1, 0))));
  // Beyond the hypotenuse, clear of it and on it.
  EXPECT_FALSE(trianglesConflict(base, t(3, 4, 5, Vec(1, 0.1, 0), Vec(1, 1, 0), Vec(0.1, 1, 0))));
  EXPECT_TRUE(
      trianglesConflict(base, t(3, 4, 5, Vec(0.9, 0.1, 0), Vec(1, 1, 0), Vec(0.1, 0.9, 0))));
  // A shared vertex: a sector beside this one, and one whose edge runs along this one's edge
  // past its end (a T-junction, not a shared edge).
  EXPECT_FALSE(
      trianglesConflict(base, t(0, 3, 4, Vec(0, 0, 0), Vec(-1, 0.5, 0), Vec(-1, -0.5, 0))));
  EXPECT_TRUE(trianglesConflict(base, t(0, 3, 4, Vec(0, 0, 0), Vec(-1, 1, 0), Vec(0, 2, 0))));
  // Symmetric, whichever is asked first.
  const auto apart = t(3, 4, 5, Vec(0.2, -1e-3, 0), Vec(0.8, -1e-3, 0), Vec(0.5, -1, 0));
  EXPECT_EQ(trianglesConflict(base, apart), trianglesConflict(apart, base));
}

INSTANTIATE_TEST_SUITE_P(Scales, Conflict,
                         ::testing::Values(std::make_pair(1.0, 0.0), std::make_pair(1.0, 1e5),
                                           std::make_pair(1e-6, 0.0), std::make_pair(1e-6, 3.0)));

TEST(Fold, AngleBetweenTheTriangles) {
  const Vec s(0, 0, 0), e(1, 0, 0);
  EXPECT_TRUE(foldAllowed(s, e, Vec::UnitZ(), Vec(0.5, 0.5, 0), 0.0));
  EXPECT_FALSE(foldAllowed(s, e, Vec::UnitZ(), Vec(0.5, -0.5, 0), 0.0));
  EXPECT_FALSE(foldAllowed(s, e, Vec::UnitZ(), Vec(0.5, 0, 1), 0.0)); // exactly 90: no margin
  const double c100 = std::cos(100 * M_PI / 180);
  EXPECT_TRUE(foldAllowed(s, e, Vec::UnitZ(), Vec(0.5, 0, 1), c100));
  EXPECT_TRUE(foldAllowed(s, e, Vec::UnitZ(), Vec(0.5, 0, -1), c100));
  EXPECT_FALSE(foldAllowed(s, e, Vec::UnitZ(), Vec(0.5, -0.1, 0.2), c100)); // folds back over
}

TEST(Neighbourhood, DuplicatesNonFiniteAndScale) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Vec> pts{Vec(0, 0, 0), Vec(2, 0, 0),   Vec(0, 2, 0), Vec(2, 2, 0),
                       Vec(0, 0, 0), Vec(nan, 0, 0), Vec(1, 1, 0)};
  const int n = static_cast<int>(pts.size());
  std::vector<int> lists;
  for (int p = 0; p < n; ++p)
    for (int q = 0; q < n; ++q) lists.push_back(q); // everyone, self included
  EngineInput in;
  in.points = pts;
  in.neighbours = lists;
  in.stride = n;
  PreparedCloud c;
  std::string why;
  ASSERT_TRUE(prepareCloud(in, 3, c, why)) << why;
  EXPECT_EQ(c.duplicates, 1u);
  EXPECT_FALSE(c.usable[4]); // the later copy goes
  EXPECT_FALSE(c.usable[5]);
  EXPECT_EQ(c.usable_count, 5u);
  EXPECT_NEAR(c.spacing, std::sqrt(2.0), 1e-12);
  // Working units: the median spacing becomes 1.
  EXPECT_NEAR((c.pos[6] - c.pos[0]).norm(), 1.0, 1e-12);
  for (int e = 0; e < c.neighbourCount(6); ++e) EXPECT_NE(c.neighbours(6)[e], 4);
  EXPECT_EQ(c.neighbourCount(6), 3);
}

TEST(Neighbourhood, TooFewPoints) {
  std::vector<Vec> pts{Vec(0, 0, 0), Vec(0, 0, 0), Vec(1, 0, 0)};
  std::vector<int> lists{1, 2, 0, 2, 0, 1};
  EngineInput in;
  in.points = pts;
  in.neighbours = lists;
  in.stride = 2;
  PreparedCloud c;
  std::string why;
  EXPECT_FALSE(prepareCloud(in, 2, c, why));
  EXPECT_FALSE(why.empty());
}

// Working cloud of `pts` with k = 30, lists from the engine's own search.
PreparedCloud prepared(const std::vector<Vec>& pts) {
  EngineInput in;
  in.points = pts;
  in.stride = 30;
  EXPECT_TRUE(nearestNeighbours(pts, in.stride, in.neighbours));
  PreparedCloud c;
  std::string why;
  EXPECT_TRUE(prepareCloud(in, in.stride, c, why)) << why;
  return c;
}

std::vector<Vec> randomSquare(std::mt19937_64& rng, int count, double side, double z) {
  std::uniform_real_distribution<double> u(0, side);
  std::vector<Vec> pts;
  for (int i = 0; i < count; ++i) pts.push_back(Vec(u(rng), u(rng), z));
  return pts;
}

TEST(Sheets, APlateFourSpacingsThickKeepsEachFaceApart) {
  // Two random faces of 3,600 points on 60 x 60 (one point per unit square: a mean
  // nearest-neighbour distance of 0.5), 2 apart: 4 spacings, inside every point's kNN radius.
  std::mt19937_64 rng(5);
  std::vector<Vec> pts = randomSquare(rng, 3600, 60, 0);
  for (const Vec& p : randomSquare(rng, 3600, 60, 2)) pts.push_back(p);
  const PreparedCloud c = prepared(pts);
  int inner = 0, kept_apart = 0, with_plane = 0;
  for (int p = 0; p < static_cast<int>(pts.size()); ++p) {
    if (pts[p].x() < 6 || pts[p].x() > 54 || pts[p].y() < 6 || pts[p].y() > 54) continue;
    ++inner;
    // Each face's own share of a 30-point list is about 21; a list cut far below that lost it.
    bool own = c.neighbourCount(p) >= 20;
    for (int e = 0; e < c.neighbourCount(p); ++e)
      own = own && pts[c.neighbours(p)[e]].z() == pts[p].z();
    kept_apart += own;
    with_plane += std::abs(c.surface_normals[p].z()) > 0.99 && c.sheet_gap[p] > 0;
  }
  // Measured 94 % and 94 %: the rest sit at voids, where p's own face is too sparse to tell.
  std::printf("[figures] plate: %d inner points, %d kept apart, %d with plane and gap\n", inner,
              kept_apart, with_plane);
  EXPECT_GT(kept_apart, 0.9 * inner);
  EXPECT_GT(with_plane, 0.9 * inner);
}

TEST(Sheets, AnEdgeThroughThePlateIsAcrossOneRoundItsRimIsNot) {
  // A split point a on the face z = 0, its plane and the gap of 2 to the face z = 2.
  PreparedCloud c;
  c.pos = {Vec(0, 0, 0), Vec(0.3, 0.2, 2), Vec(1.5, 0, 1), Vec(1, 0.5, 0)};
  c.surface_normals = {Vec(0, 0, 1), Vec::Zero(), Vec::Zero(), Vec::Zero()};
  c.sheet_gap = {2.0f, 0.0f, 0.0f, 0.0f};
  EXPECT_TRUE(c.acrossSheets(0, 1));  // straight through the plate, 2 off a's plane
  EXPECT_TRUE(c.acrossSheets(1, 0));  // either way round
  EXPECT_FALSE(c.acrossSheets(0, 2)); // half the gap off: round the rim
  EXPECT_FALSE(c.acrossSheets(0, 3)); // along a's own face
  EXPECT_FALSE(c.acrossSheets(1, 2)); // neither end knows of a second sheet
  // A point where the sheets meet has no surface normal, but its own sheet's plane counts.
  c.surface_normals[0] = Vec::Zero();
  EXPECT_FALSE(c.acrossSheets(0, 1));
  c.sheet_planes = {{0, Eigen::Vector3f(0, 0, 1)}};
  EXPECT_TRUE(c.acrossSheets(0, 1));
}

TEST(Sheets, CreasesAndScanRingsAreNotSheets) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(0, 40);
  // A right-angled crease, randomly sampled: its second face's offsets start at the crease.
  std::vector<Vec> crease;
  for (int i = 0; i < 3000; ++i) crease.push_back(Vec(u(rng) / 2, u(rng), 0));
  for (int i = 0; i < 3000; ++i) crease.push_back(Vec(0, u(rng), u(rng) / 2));
  // LiDAR rings round a pole: flat circles stacked 3 apart, 0.3 apart along each.
  std::vector<Vec> pole;
  for (int ring = 0; ring < 8; ++ring)
    for (int i = 0; i < 200; ++i) {
      const double phi = 2 * M_PI * i / 200;
      pole.push_back(Vec(10 * std::cos(phi), 10 * std::sin(phi), 3.0 * ring));
    }
  for (const auto* pts : {&crease, &pole}) {
    const PreparedCloud c = prepared(*pts);
    int split = 0;
    for (int p = 0; p < static_cast<int>(pts->size()); ++p) split += c.sheet_gap[p] > 0;
    // Measured: none on either. A few would only cost those points their second face.
    std::printf("[figures] %zu points, %d with a sheet gap\n", pts->size(), split);
    EXPECT_LE(split, static_cast<int>(pts->size()) / 100) << pts->size() << " points";
  }
}

} // namespace
} // namespace detail
} // namespace pcl_ipd
