// The engine's own kNN against brute force, on the clouds that break search structures:
// duplicates, flat and collinear sets, clusters far apart, fewer points than k.
#include <pcl_ipd/engine/nearest_neighbours.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

namespace {

using Vec = Eigen::Vector3d;

double uniform(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Squared distances of the brute-force k nearest, sorted. Exact ties at the k-th distance may
// pick a different point, so distances (not indices) are what must agree.
std::vector<double> bruteDistances(const std::vector<Vec>& pts, int p, int k) {
  std::vector<double> d;
  for (int q = 0; q < static_cast<int>(pts.size()); ++q)
    if (q != p) d.push_back((pts[q] - pts[p]).squaredNorm());
  std::sort(d.begin(), d.end());
  d.resize(std::min<std::size_t>(d.size(), static_cast<std::size_t>(k)));
  return d;
}

void expectExact(const std::vector<Vec>& pts, int k) {
  std::vector<int> nn;
  ASSERT_TRUE(pcl_ipd::nearestNeighbours(pts, k, nn));
  ASSERT_EQ(nn.size(), pts.size() * static_cast<std::size_t>(k));
  for (int p = 0; p < static_cast<int>(pts.size()); ++p) {
    const std::vector<double> want = bruteDistances(pts, p, k);
    const int* list = nn.data() + static_cast<std::size_t>(p) * k;
    for (int e = 0; e < k; ++e) {
      if (e >= static_cast<int>(want.size())) {
        EXPECT_EQ(list[e], -1) << "point " << p << " entry " << e;
        continue;
      }
      ASSERT_GE(list[e], 0) << "point " << p << " entry " << e;
      EXPECT_NE(list[e], p);
      EXPECT_EQ((pts[list[e]] - pts[p]).squaredNorm(), want[e]) << "point " << p << " entry " << e;
      for (int f = 0; f < e; ++f) EXPECT_NE(list[f], list[e]) << "point " << p << " repeats";
    }
  }
}

TEST(NearestNeighbours, MatchesBruteForceOnRandomClouds) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<Vec> pts(300 + 200 * trial);
    for (Vec& v : pts) v = Vec(uniform(rng), uniform(rng), uniform(rng)) * (1 + trial * 100);
    expectExact(pts, 30);
  }
}

TEST(NearestNeighbours, FlatCollinearDuplicatedAndClustered) {
  std::mt19937_64 rng(3);
  std::vector<Vec> flat(500), line(200), dup, clusters;
  for (Vec& v : flat) v = Vec(uniform(rng), uniform(rng), 0);
  for (Vec& v : line) v = Vec(uniform(rng), 0, 0);
  for (int i = 0; i < 120; ++i) dup.push_back(Vec(i % 7, 0, i % 3)); // many exact copies
  for (int i = 0; i < 400; ++i)
    clusters.push_back(Vec(uniform(rng), uniform(rng), uniform(rng)) +
                       (i % 2 ? 1e6 : 0) * Vec::Ones());
  expectExact(flat, 30);
  expectExact(line, 20);
  expectExact(dup, 35);
  expectExact(clusters, 30);
}

// Distances whose squares are subnormal: a search that pruned with a bound carried over from
// the previous query lost neighbours there (the bound's widening is relative, their rounding
// absolute).
TEST(NearestNeighbours, SubnormalDistancesListEveryNeighbour) {
  std::vector<Vec> row;
  for (int i = 0; i < 4; ++i) row.push_back(Vec(i * 1e-162, 0, 0));
  expectExact(row, 3);
  std::mt19937_64 rng(11);
  std::vector<Vec> tiny(2000);
  for (Vec& v : tiny) v = Vec(uniform(rng), uniform(rng), uniform(rng)) * 1e-160;
  expectExact(tiny, 30);
}

// More copies than k, spread over several leaves: each copy must list the lowest-index others,
// or the engine cannot tell which copy to keep (a LiDAR sweep's 5,032 no-return points at the
// origin kept thousands of copies).
TEST(NearestNeighbours, LargeGroupsOfCopiesListTheLowestIndices) {
  std::mt19937_64 rng(11);
  std::vector<Vec> pts;
  std::vector<int> copies;
  for (int i = 0; i < 3000; ++i) {
    if (i % 3 == 0) {
      copies.push_back(i);
      pts.push_back(Vec::Zero());
    } else {
      pts.push_back(Vec(uniform(rng), uniform(rng), uniform(rng)) - Vec::Constant(0.5));
    }
  }
  const int k = 35;
  std::vector<int> nn;
  ASSERT_TRUE(pcl_ipd::nearestNeighbours(pts, k, nn));
  for (const int p : copies) {
    std::vector<int> want;
    for (const int q : copies)
      if (q != p && static_cast<int>(want.size()) < k) want.push_back(q);
    const std::vector<int> got(nn.begin() + static_cast<std::ptrdiff_t>(p) * k,
                               nn.begin() + static_cast<std::ptrdiff_t>(p + 1) * k);
    EXPECT_EQ(got, want) << "copy " << p;
  }
}

TEST(NearestNeighbours, FewerPointsThanKArePadded) {
  expectExact({Vec(0, 0, 0), Vec(1, 0, 0), Vec(0, 1, 0)}, 5);
  std::vector<int> nn;
  EXPECT_TRUE(pcl_ipd::nearestNeighbours({}, 30, nn));
  EXPECT_TRUE(nn.empty());
}

TEST(NearestNeighbours, RepeatedRunsAgree) {
  std::mt19937_64 rng(5);
  std::vector<Vec> pts(40000);
  for (Vec& v : pts) v = Vec(uniform(rng), uniform(rng), uniform(rng));
  std::vector<int> a, b;
  ASSERT_TRUE(pcl_ipd::nearestNeighbours(pts, 30, a));
  ASSERT_TRUE(pcl_ipd::nearestNeighbours(pts, 30, b));
  EXPECT_EQ(a, b);
}

TEST(NearestNeighbours, AmongASubsetMatchesBruteForceAndTheSinkAgrees) {
  std::mt19937_64 rng(9);
  std::vector<Vec> pts(3000);
  for (Vec& v : pts) v = Vec(uniform(rng), uniform(rng), uniform(rng));
  std::vector<char> usable(pts.size(), 1);
  for (std::size_t p = 0; p < pts.size(); p += 3) usable[p] = 0;
  std::vector<int> queries;
  for (int p = 0; p < static_cast<int>(pts.size()); p += 7) queries.push_back(p);
  const int k = 12;
  std::vector<int> lists;
  pcl_ipd::nearestNeighboursAmong(pts, usable, queries, k, lists);
  std::vector<int> sunk(lists.size(), -1);
  pcl_ipd::nearestNeighboursAmong(pts, usable, queries, k, [&](int q, const int* l, int count) {
    std::copy(l, l + count, sunk.begin() + static_cast<std::ptrdiff_t>(q) * k);
  });
  EXPECT_EQ(sunk, lists);
  for (std::size_t q = 0; q < queries.size(); ++q) {
    const int p = queries[q];
    std::vector<double> brute;
    for (int o = 0; o < static_cast<int>(pts.size()); ++o)
      if (o != p && usable[o]) brute.push_back((pts[o] - pts[p]).squaredNorm());
    std::sort(brute.begin(), brute.end());
    for (int e = 0; e < k; ++e) {
      const int o = lists[q * k + e];
      ASSERT_GE(o, 0);
      EXPECT_TRUE(usable[o]);
      EXPECT_EQ((pts[o] - pts[p]).squaredNorm(), brute[e]);
    }
  }
}

TEST(NearestNeighbours, AmongFewerThanKPadsAndTellsTheCount) {
  const std::vector<Vec> pts{Vec(0, 0, 0), Vec(1, 0, 0), Vec(0, 2, 0), Vec(0, 0, 3), Vec(4, 4, 4)};
  const std::vector<char> usable{1, 0, 1, 1, 0};
  const std::vector<int> queries{0, 1, 4};
  std::vector<int> lists;
  pcl_ipd::nearestNeighboursAmong(pts, usable, queries, 4, lists);
  // Point 0 has two usable others, 1 and 4 (not usable themselves) have three.
  EXPECT_EQ(lists, (std::vector<int>{2, 3, -1, -1, 0, 2, 3, -1, 3, 2, 0, -1}));
  std::vector<int> counts(queries.size(), -1);
  pcl_ipd::nearestNeighboursAmong(pts, usable, queries, 4,
                                  [&](int q, const int*, int count) { counts[q] = count; });
  EXPECT_EQ(counts, (std::vector<int>{2, 3, 3}));
}

TEST(NearestNeighbours, CancelStopsAtAChunk) {
  std::vector<Vec> pts(50000);
  for (int i = 0; i < 50000; ++i) pts[i] = Vec(i % 100, i / 100 % 100, i / 10000);
  int calls = 0;
  std::vector<int> nn;
  EXPECT_FALSE(pcl_ipd::nearestNeighbours(pts, 10, nn, [&](const pcl_ipd::Progress& p) {
    EXPECT_STREQ(p.stage, "neighbours");
    return ++calls < 2;
  }));
  EXPECT_EQ(calls, 2);
}

} // namespace
