// The per-candidate work of an active edge: its influence region (eqs. 1-4, with the F2'/F3'
// renewal) and the candidate energy E' (eq. 8), on real front edges of a half-grown sphere.
#include "fixtures.h"

#include "engine/energy.h"
#include "engine/influence_region.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace pcl_ipd_microbench {
namespace {

// Many edges (the patch's whole front is fewer), with their renewal cases, so that the timing is
// not that of one edge replayed with a perfectly trained branch predictor.
constexpr std::size_t kEdges = 1024;

struct EdgeCase {
  int i, j;
  Eigen::Vector3d nij;
  pcl_ipd::detail::InfluenceRegion region;
  const int* candidates; ///< kNN of i in the working cloud: what the grower considers first
  int count;
};

struct EdgeSet {
  std::vector<EdgeCase> edges;
  double theta = 0, cos_fold = 0;
  double inside = 0; ///< share of candidates inside their edge's region
  std::size_t candidates = 0;
  std::string error;
};

const EdgeSet& edgeSet() {
  static const EdgeSet set = [] {
    EdgeSet s;
    GrownPatch& patch = grownPatch();
    if (!patch.error.empty()) {
      s.error = patch.error;
      return s;
    }
    const pcl_ipd::Parameters params;
    s.theta = params.theta;
    s.cos_fold = std::cos(params.max_normal_deviation);
    std::size_t inside = 0;
    for (std::size_t f : spreadPicks(patch.front.size(), kEdges)) {
      const auto [i, j] = patch.front[f];
      const Eigen::Vector3d nij =
          patch.mesh.normal(patch.mesh.frontTriangle(patch.mesh.findEdge(i, j)));
      EdgeCase e{
          i,
          j,
          nij,
          pcl_ipd::detail::buildRegion(patch.mesh, patch.cloud.pos, i, j, nij, s.theta, s.cos_fold),
          patch.cloud.neighbours(i),
          patch.cloud.neighbourCount(i)};
      for (int c = 0; c < e.count; ++c)
        inside += e.region.contains(patch.cloud.pos[e.candidates[c]]);
      s.candidates += static_cast<std::size_t>(e.count);
      s.edges.push_back(e);
    }
    s.inside =
        static_cast<double>(inside) / static_cast<double>(std::max<std::size_t>(1, s.candidates));
    return s;
  }();
  return set;
}

// Checks the shared input and reports its shape; false (after SkipWithError) when unusable.
bool ready(benchmark::State& state, const EdgeSet& set) {
  if (!set.error.empty()) {
    state.SkipWithError(set.error.c_str());
    return false;
  }
  state.counters["candidates_per_edge"] =
      static_cast<double>(set.candidates) / static_cast<double>(set.edges.size());
  state.counters["inside_share"] = set.inside;
  state.counters["front_edges"] = static_cast<double>(grownPatch().front.size());
  return true;
}

void BM_RegionBuild(benchmark::State& state) {
  const EdgeSet& set = edgeSet();
  if (!ready(state, set)) return;
  const GrownPatch& patch = grownPatch();
  std::size_t e = 0;
  for (auto _ : state) {
    const EdgeCase& c = set.edges[e];
    auto r = pcl_ipd::detail::buildRegion(patch.mesh, patch.cloud.pos, c.i, c.j, c.nij, set.theta,
                                          set.cos_fold);
    benchmark::DoNotOptimize(r);
    if (++e == set.edges.size()) e = 0;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RegionBuild)->Unit(benchmark::kNanosecond);

// Items are candidates: the rate is the per-candidate cost of the region test.
void BM_RegionContains(benchmark::State& state) {
  const EdgeSet& set = edgeSet();
  if (!ready(state, set)) return;
  const auto& pos = grownPatch().cloud.pos;
  std::size_t e = 0;
  std::int64_t items = 0;
  for (auto _ : state) {
    const EdgeCase& c = set.edges[e];
    for (int k = 0; k < c.count; ++k) {
      bool in = c.region.contains(pos[c.candidates[k]]);
      benchmark::DoNotOptimize(in);
    }
    items += c.count;
    if (++e == set.edges.size()) e = 0;
  }
  state.SetItemsProcessed(items);
}
BENCHMARK(BM_RegionContains)->Unit(benchmark::kNanosecond);

void BM_CandidateEnergy(benchmark::State& state) {
  const EdgeSet& set = edgeSet();
  if (!ready(state, set)) return;
  const auto mode = static_cast<pcl_ipd::EnergyMode>(state.range(0));
  state.SetLabel(mode == pcl_ipd::EnergyMode::Literal ? "Literal" : "HalfAngle");
  const auto& pos = grownPatch().cloud.pos;
  std::size_t e = 0;
  std::int64_t items = 0;
  for (auto _ : state) {
    const EdgeCase& c = set.edges[e];
    for (int k = 0; k < c.count; ++k) {
      double energy =
          pcl_ipd::detail::candidateEnergy(pos[c.i], pos[c.j], pos[c.candidates[k]], mode);
      benchmark::DoNotOptimize(energy);
    }
    items += c.count;
    if (++e == set.edges.size()) e = 0;
  }
  state.SetItemsProcessed(items);
}
BENCHMARK(BM_CandidateEnergy)
    ->Arg(static_cast<int>(pcl_ipd::EnergyMode::Literal))
    ->Arg(static_cast<int>(pcl_ipd::EnergyMode::HalfAngle))
    ->Unit(benchmark::kNanosecond);

// What ranking one edge's candidates costs, region first and E' only for those inside, as the
// grower does (its shape and fold-tier checks left out). Items are candidates.
void BM_RegionThenEnergy(benchmark::State& state) {
  const EdgeSet& set = edgeSet();
  if (!ready(state, set)) return;
  const auto& pos = grownPatch().cloud.pos;
  const pcl_ipd::EnergyMode mode = pcl_ipd::Parameters().energy;
  std::size_t e = 0;
  std::int64_t items = 0;
  for (auto _ : state) {
    const EdgeCase& c = set.edges[e];
    double best = HUGE_VAL;
    for (int k = 0; k < c.count; ++k) {
      const Eigen::Vector3d& pg = pos[c.candidates[k]];
      if (!c.region.contains(pg)) continue;
      best = std::min(best, pcl_ipd::detail::candidateEnergy(pos[c.i], pos[c.j], pg, mode));
    }
    benchmark::DoNotOptimize(best);
    items += c.count;
    if (++e == set.edges.size()) e = 0;
  }
  state.SetItemsProcessed(items);
}
BENCHMARK(BM_RegionThenEnergy)->Unit(benchmark::kNanosecond);

} // namespace
} // namespace pcl_ipd_microbench
