// The integrity test (paper §III.D): grid look-up plus triangle-triangle conflicts, for the
// triangles the grower would try on the front of a half-grown sphere and for triangles laid
// over its meshed part; and the raw conflict predicate on the pairs those tests meet.
#include "fixtures.h"

#include "engine/influence_region.h"
#include "engine/integrity.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace pcl_ipd_microbench {
namespace {

using pcl_ipd::detail::IndexedTriangle;
using pcl_ipd::detail::IntegrityChecker;
using pcl_ipd::detail::Triangle;

constexpr std::size_t kFrontEdges = 1024;
constexpr std::size_t kInteriorEdges = 1024;
constexpr std::size_t kPairsPerKind = 1024;

enum CandidateSet { kFront = 0, kInterior = 1 };
const char* const kSetNames[] = {"front", "interior"};

enum PairKind { kSeparate = 0, kVertex = 1, kEdge = 2, kOverlap = 3 };
const char* const kPairNames[] = {"separate", "shared_vertex", "shared_edge", "overlap"};

struct Workload {
  /// kFront: (i, j, g) for front edges i->j and the kNN candidates g that pass the region and
  /// fold tests, roughly what reaches IntegrityChecker::fits in the grower (which also checks
  /// edge lengths and surface deviation first). kInterior: (a, b, g) on inner edges with g a
  /// neighbour of a, lying over existing triangles: more hits, and conflicts that end the scan.
  std::vector<Triangle> sets[2];
  double fit_share[2] = {0, 0};
  double hits_per_query[2] = {0, 0};
  /// Candidate/mesh pairs met by those tests, by how they touch.
  std::vector<std::pair<IndexedTriangle, IndexedTriangle>> pairs[4];
  std::string error;
};

std::vector<Triangle> frontCandidates(const GrownPatch& patch) {
  const pcl_ipd::Parameters params;
  const double cos_fold = std::cos(params.max_normal_deviation);
  const auto& mesh = patch.mesh;
  const auto& pos = patch.cloud.pos;
  std::vector<Triangle> out;
  for (std::size_t f : spreadPicks(patch.front.size(), kFrontEdges)) {
    const auto [i, j] = patch.front[f];
    const int t0 = mesh.frontTriangle(mesh.findEdge(i, j));
    const int k = mesh.thirdVertex(t0, i, j);
    const Eigen::Vector3d& nij = mesh.normal(t0);
    const auto region = pcl_ipd::detail::buildRegion(mesh, pos, i, j, nij, params.theta, cos_fold);
    std::vector<int> seen;
    for (int v : {i, j})
      for (int s = 0; s < patch.cloud.neighbourCount(v); ++s) {
        const int g = patch.cloud.neighbours(v)[s];
        if (g == i || g == j || g == k || std::find(seen.begin(), seen.end(), g) != seen.end())
          continue;
        seen.push_back(g);
        if (mesh.kind(g) == pcl_ipd::detail::VertexKind::Fixed || !region.contains(pos[g]) ||
            !pcl_ipd::detail::foldAllowed(pos[i], pos[j], nij, pos[g], cos_fold))
          continue;
        out.push_back({i, j, g});
      }
  }
  return out;
}

std::vector<Triangle> interiorCandidates(const GrownPatch& patch) {
  const auto& mesh = patch.mesh;
  std::vector<std::pair<int, int>> inner;
  for (int a = 0; a < mesh.vertexCount(); ++a)
    if (mesh.kind(a) == pcl_ipd::detail::VertexKind::Fixed)
      mesh.forEachEdge(a, [&](int e, int b) {
        if (a < b && mesh.edgeTriangle(e, 1) >= 0) inner.emplace_back(a, b);
      });
  std::vector<Triangle> out;
  // A few neighbours per edge: the nearest are the ones the grower would rank first.
  constexpr int kPerEdge = 4;
  for (std::size_t p : spreadPicks(inner.size(), kInteriorEdges)) {
    const auto [a, b] = inner[p];
    int taken = 0;
    for (int s = 0; s < patch.cloud.neighbourCount(a) && taken < kPerEdge; ++s) {
      const int g = patch.cloud.neighbours(a)[s];
      if (g == b) continue;
      out.push_back({a, b, g});
      ++taken;
    }
  }
  return out;
}

// The query box IntegrityChecker::fits uses: the bounding box with a relative pad far below
// the sampling, so this is the same look-up up to rounding.
void boxOf(const IndexedTriangle& t, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  lo = t.p[0].cwiseMin(t.p[1]).cwiseMin(t.p[2]);
  hi = t.p[0].cwiseMax(t.p[1]).cwiseMax(t.p[2]);
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(1e-8 * (hi - lo).norm());
  lo -= pad;
  hi += pad;
}

Workload& workload() {
  static Workload w = [] {
    Workload out;
    GrownPatch& patch = grownPatch();
    if (!patch.error.empty()) {
      out.error = patch.error;
      return out;
    }
    out.sets[kFront] = frontCandidates(patch);
    out.sets[kInterior] = interiorCandidates(patch);
    IntegrityChecker checker(patch.cloud.pos, patch.mesh, patch.grid);
    std::vector<std::pair<IndexedTriangle, IndexedTriangle>> all[4];
    std::vector<int> ids;
    for (int s = 0; s < 2; ++s) {
      const auto& set = out.sets[s];
      if (set.empty()) {
        out.error = std::string("no ") + kSetNames[s] + " candidates";
        return out;
      }
      std::size_t fit = 0, hits = 0;
      for (const Triangle& t : set) {
        fit += checker.fits(t[0], t[1], t[2]);
        const IndexedTriangle ct = checker.make(t[0], t[1], t[2]);
        Eigen::Vector3d lo, hi;
        boxOf(ct, lo, hi);
        patch.grid.query(lo, hi, ids);
        hits += ids.size();
        for (int id : ids) {
          const Triangle& m = patch.mesh.triangles()[id];
          const IndexedTriangle mt = checker.make(m[0], m[1], m[2]);
          int shared = 0;
          for (int a : t) shared += static_cast<int>(std::count(m.begin(), m.end(), a));
          const PairKind kind =
              pcl_ipd::detail::trianglesConflict(ct, mt) ? kOverlap : static_cast<PairKind>(shared);
          // Three shared vertices is the same triangle, which the grower never proposes.
          if (shared < 3) all[kind].emplace_back(ct, mt);
        }
      }
      out.fit_share[s] = static_cast<double>(fit) / static_cast<double>(set.size());
      out.hits_per_query[s] = static_cast<double>(hits) / static_cast<double>(set.size());
    }
    for (int k = 0; k < 4; ++k) {
      if (all[k].empty()) {
        out.error = std::string("no ") + kPairNames[k] + " pairs";
        return out;
      }
      for (std::size_t p : spreadPicks(all[k].size(), kPairsPerKind))
        out.pairs[k].push_back(all[k][p]);
    }
    return out;
  }();
  return w;
}

bool ready(benchmark::State& state, const Workload& w) {
  if (w.error.empty()) return true;
  state.SkipWithError(w.error.c_str());
  return false;
}

void BM_GridQuery(benchmark::State& state) {
  Workload& w = workload();
  if (!ready(state, w)) return;
  const int s = static_cast<int>(state.range(0));
  state.SetLabel(kSetNames[s]);
  GrownPatch& patch = grownPatch();
  const IntegrityChecker checker(patch.cloud.pos, patch.mesh, patch.grid);
  std::vector<IndexedTriangle> tris;
  for (const Triangle& t : w.sets[s]) tris.push_back(checker.make(t[0], t[1], t[2]));
  std::vector<int> ids;
  std::size_t c = 0;
  for (auto _ : state) {
    Eigen::Vector3d lo, hi;
    boxOf(tris[c], lo, hi);
    patch.grid.query(lo, hi, ids);
    benchmark::DoNotOptimize(ids.data());
    if (++c == tris.size()) c = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["hits_per_query"] = w.hits_per_query[s];
}
BENCHMARK(BM_GridQuery)->Arg(kFront)->Arg(kInterior)->Unit(benchmark::kNanosecond);

// The whole test of one candidate triangle: grid look-up, then conflicts against every hit
// until the first one.
void BM_IntegrityFits(benchmark::State& state) {
  Workload& w = workload();
  if (!ready(state, w)) return;
  const int s = static_cast<int>(state.range(0));
  state.SetLabel(kSetNames[s]);
  GrownPatch& patch = grownPatch();
  IntegrityChecker checker(patch.cloud.pos, patch.mesh, patch.grid);
  const auto& set = w.sets[s];
  std::size_t c = 0;
  for (auto _ : state) {
    const Triangle& t = set[c];
    bool fits = checker.fits(t[0], t[1], t[2]);
    benchmark::DoNotOptimize(fits);
    if (++c == set.size()) c = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["fit_share"] = w.fit_share[s];
  state.counters["candidates"] = static_cast<double>(set.size());
}
BENCHMARK(BM_IntegrityFits)->Arg(kFront)->Arg(kInterior)->Unit(benchmark::kNanosecond);

void BM_TrianglesConflict(benchmark::State& state) {
  Workload& w = workload();
  if (!ready(state, w)) return;
  const int k = static_cast<int>(state.range(0));
  state.SetLabel(kPairNames[k]);
  const auto& pairs = w.pairs[k];
  std::size_t c = 0;
  for (auto _ : state) {
    bool conflict = pcl_ipd::detail::trianglesConflict(pairs[c].first, pairs[c].second);
    benchmark::DoNotOptimize(conflict);
    if (++c == pairs.size()) c = 0;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TrianglesConflict)->DenseRange(kSeparate, kOverlap)->Unit(benchmark::kNanosecond);

} // namespace
} // namespace pcl_ipd_microbench
