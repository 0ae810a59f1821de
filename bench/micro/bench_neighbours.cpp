// kNN queries (what pcl::ImprovedIPD runs before the engine) and the engine's clean-up of the
// lists into its working cloud (detail::prepareCloud).
#include "fixtures.h"

#include "engine/neighbourhood.h"

#include <pcl_ipd/engine/nearest_neighbours.h>

#include <benchmark/benchmark.h>

#include <pcl/search/kdtree.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ipd_microbench {
namespace {

// sorted = false as in pcl::ImprovedIPD: the engine sorts the lists itself.
using Tree = pcl::search::KdTree<pcl::PointXYZ>;

void BM_KdTreeBuild(benchmark::State& state) {
  const auto& cloud = sphereCloud(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    Tree tree(false);
    tree.setInputCloud(cloud);
    benchmark::DoNotOptimize(tree.getInputCloud());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(cloud->size()));
}
BENCHMARK(BM_KdTreeBuild)->Arg(100000)->Unit(benchmark::kMillisecond);

// Every point queried once, single-threaded (the wrapper spreads this loop over OpenMP threads).
void BM_KdTreeKnnAll(benchmark::State& state) {
  const auto& cloud = sphereCloud(static_cast<std::size_t>(state.range(0)));
  const int k = static_cast<int>(state.range(1));
  Tree tree(false);
  tree.setInputCloud(cloud);
  pcl::Indices nn;
  std::vector<float> d2;
  for (auto _ : state) {
    for (const auto& p : *cloud) {
      tree.nearestKSearch(p, k, nn, d2);
      benchmark::DoNotOptimize(nn.data());
    }
    benchmark::ClobberMemory();
  }
  const auto queries = state.iterations() * static_cast<std::int64_t>(cloud->size());
  state.SetItemsProcessed(queries);
  state.counters["per_query"] = benchmark::Counter(
      static_cast<double>(queries), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_KdTreeKnnAll)
    ->Args({100000, kEngineK})
    ->Args({100000, kWrapperStride})
    ->ArgNames({"n", "k"})
    ->Unit(benchmark::kMillisecond);

// One query per iteration, walking through the cloud in index order like the wrapper's loop.
void BM_KdTreeKnnQuery(benchmark::State& state) {
  const auto& cloud = sphereCloud(static_cast<std::size_t>(state.range(0)));
  const int k = static_cast<int>(state.range(1));
  Tree tree(false);
  tree.setInputCloud(cloud);
  pcl::Indices nn;
  std::vector<float> d2;
  std::size_t p = 0;
  for (auto _ : state) {
    tree.nearestKSearch((*cloud)[p], k, nn, d2);
    benchmark::DoNotOptimize(nn.data());
    if (++p == cloud->size()) p = 0;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_KdTreeKnnQuery)
    ->Args({100000, kEngineK})
    ->ArgNames({"n", "k"})
    ->Unit(benchmark::kMicrosecond);

// The engine's own k-d tree (what pcl::ImprovedIPD uses when no search method is set): build
// and all queries, on however many OpenMP threads the machine gives.
void BM_EngineKnnAll(benchmark::State& state) {
  const auto& points = spherePoints(static_cast<std::size_t>(state.range(0)));
  const int k = static_cast<int>(state.range(1));
  std::vector<int> lists;
  for (auto _ : state) {
    const bool ok = pcl_ipd::nearestNeighbours(points, k, lists);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(lists.data());
    benchmark::ClobberMemory();
  }
  const auto queries = state.iterations() * static_cast<std::int64_t>(points.size());
  state.SetItemsProcessed(queries);
  state.counters["per_query"] = benchmark::Counter(
      static_cast<double>(queries), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_EngineKnnAll)
    ->Args({100000, kWrapperStride})
    ->ArgNames({"n", "k"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Duplicates, spacing, normalisation, sorted and trimmed lists, kNN radii and plane fits: the
// engine's "preparation" stage on lists of stride k + 5.
void BM_PrepareCloud(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const pcl_ipd::EngineInput in = engineInput(n);
  pcl_ipd::detail::PreparedCloud cloud;
  std::string message;
  for (auto _ : state) {
    const bool ok = pcl_ipd::detail::prepareCloud(in, kEngineK, cloud, message);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(cloud.knn.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}
BENCHMARK(BM_PrepareCloud)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace pcl_ipd_microbench
