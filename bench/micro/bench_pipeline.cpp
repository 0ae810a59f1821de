// The whole engine, triangulate(), with the kNN lists computed beforehand: preparation, growth,
// hole filling and output, without the queries pcl::ImprovedIPD runs first.
#include "fixtures.h"

#include <benchmark/benchmark.h>

#include <cstdint>
#include <utility>

namespace pcl_ipd_microbench {
namespace {

void BM_Triangulate(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const pcl_ipd::EngineInput in = engineInput(n);
  const pcl_ipd::Parameters params;
  double preparation = 0, growth = 0, holes = 0, output = 0;
  std::size_t triangles = 0;
  for (auto _ : state) {
    state.PauseTiming(); // the engine consumes its input: copy it outside the clock
    pcl_ipd::EngineInput copy = in;
    state.ResumeTiming();
    const pcl_ipd::Result r = pcl_ipd::triangulate(std::move(copy), params);
    if (!r.ok) {
      state.SkipWithError(r.message.c_str());
      break;
    }
    preparation += r.times.preparation;
    growth += r.times.growth;
    holes += r.times.holes;
    output += r.times.output;
    triangles = r.triangles.size();
    benchmark::DoNotOptimize(r.triangles.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  // The engine's own stage clocks (wall time), so that growth can be read apart from the rest.
  const auto ms = [](double seconds) {
    return benchmark::Counter(1e3 * seconds, benchmark::Counter::kAvgIterations);
  };
  state.counters["prep_ms"] = ms(preparation);
  state.counters["growth_ms"] = ms(growth);
  state.counters["holes_ms"] = ms(holes);
  state.counters["output_ms"] = ms(output);
  state.counters["triangles"] = static_cast<double>(triangles);
}
// A longer minimum time: one 100k run takes about a second, and a single sample on a loaded
// machine says little.
BENCHMARK(BM_Triangulate)->Arg(10000)->Arg(100000)->MinTime(2.0)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace pcl_ipd_microbench
