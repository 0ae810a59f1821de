/// \file pcl_ipd_bench.cpp
/// \brief ImprovedIPD beside PCL's greedy projection and CGAL's advancing front: time, memory and
/// mesh quality on sampled shapes and the shipped data, as a markdown report and a CSV.
///
/// The parent only makes the inputs and writes the reports; every method run is a child process
/// (bench_child.h), so no thread may start here before the forks.

#include "bench_child.h"
#include "bench_csv.h"
#include "bench_inputs.h"
#include "bench_options.h"
#include "bench_report.h"
#include "bench_summary.h"
#include "machine_info.h"
#include "organized_bench.h"

#include <cstdio>
#include <set>
#include <string>
#include <tuple>
#include <vector>

namespace {

using namespace pcl_ipd_bench;

class Bench {
public:
  explicit Bench(const Options& o) : o_(o) {
    ctx_.options = &o_;
    ctx_.started = utcNow();
    ctx_.load_started = loadAverage();
  }

  void runInput(const Input& input) {
    std::fprintf(stderr, "%s: %zu points, mean spacing %.4g\n", input.name.c_str(),
                 input.points.size(), input.spacing);
    for (const Method m : o_.methods) {
      if (m == Method::IpdSensor && !input.scan) continue; // only scans have a sensor
      Row row;
      row.input = InputInfo::of(input);
      row.method = m;
      const auto key = std::make_tuple(input.family, input.noise, m);
      if (input.sampled && timed_out_.count(key)) {
        row.skipped = "timed out at a smaller size";
      } else {
        for (int r = 0; r < o_.repeat; ++r) {
          // The mesh is checked fully once; repetitions need only its hash to compare.
          row.runs.push_back(runIsolated(m, input, o_.timeout, r == 0));
          const RunRecord& rec = row.runs.back();
          printRun(m, r, rec);
          if (rec.outcome != Outcome::Ok) break; // a crash or hang would only repeat
        }
        if (row.runs.back().outcome == Outcome::Timeout) timed_out_.insert(key);
        for (const std::string& w : repetitionWarnings(row))
          std::fprintf(stderr, "  warning: %s\n", w.c_str());
      }
      rows_.push_back(std::move(row));
    }
    write(false);
  }

  void note(const std::string& text) {
    std::fprintf(stderr, "%s\n", text.c_str());
    ctx_.notes.push_back(text);
  }

  /// Rewrites the reports: after each input, so that an interrupted run leaves its results.
  /// Returns false when a file could not be written.
  bool write(bool complete) {
    ctx_.complete = complete;
    ctx_.finished = utcNow();
    ctx_.load_now = loadAverage();
    bool ok = true;
    auto put = [&ok](const std::string& path, const std::string& content) {
      const std::string problem = writeFileAtomically(path, content);
      if (!problem.empty()) {
        std::fprintf(stderr, "pcl_ipd_bench: %s\n", problem.c_str());
        ok = false;
      }
    };
    if (!o_.csv.empty()) put(o_.csv, renderCsv(rows_));
    if (!o_.markdown.empty()) put(o_.markdown, renderMarkdown(ctx_, rows_));
    if (o_.markdown.empty() && complete) std::fputs(renderMarkdown(ctx_, rows_).c_str(), stdout);
    return ok;
  }

private:
  static void printRun(Method m, int r, const RunRecord& rec) {
    std::fprintf(stderr, "  %-21s run %d: ", methodName(m), r + 1);
    if (rec.outcome != Outcome::Ok) {
      std::fprintf(stderr, "%s\n", outcomeText(rec).c_str());
      return;
    }
    std::fprintf(stderr, "%.3f s, peak %.1f MiB", rec.measurement.total_seconds,
                 static_cast<double>(rec.measurement.peak_bytes) / (1024.0 * 1024.0));
    if (rec.has_quality && rec.quality.full)
      std::fprintf(stderr, ", %llu triangles, %s (checks %.1f s)\n",
                   static_cast<unsigned long long>(rec.quality.triangles),
                   rec.quality.clean_manifold ? "clean" : "NOT clean", rec.quality.check_seconds);
    else if (rec.has_quality)
      std::fprintf(stderr, ", %llu triangles\n",
                   static_cast<unsigned long long>(rec.quality.triangles));
    else
      std::fprintf(stderr, ", %s\n", rec.quality_problem.c_str());
  }

  Options o_;
  ReportContext ctx_;
  std::vector<Row> rows_;
  std::set<std::tuple<std::string, double, Method>> timed_out_;
};

} // namespace

int main(int argc, char** argv) {
  // Organized clouds are a separate comparison, run in this process (no forks there).
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--organized") return runOrganizedBench(argc, argv);
  const Options o = parseOptions(argc, argv);
  setIpdBlockPoints(o.block_points);
  Bench bench(o);
  int status = 0;

  for (const pcl_ipd_test::Sampling mode : o.sampling)
    for (const std::string& shape : o.shapes)
      for (const std::size_t n : o.sizes) {
        std::fprintf(stderr, "sampling %s (%s) with %zu points ...\n", shape.c_str(),
                     pcl_ipd_test::samplingName(mode), n);
        const pcl_ipd_test::Sample clean = sampleShape(shape, n, mode);
        for (const double sigma : o.noise) bench.runInput(makeShapeInput(clean, n, sigma));
      }

  for (const std::string& path : o.files) {
    Input input;
    const std::string problem = loadFileInput(path, input);
    if (!problem.empty()) {
      bench.note("skipped " + path + ": " + problem);
      status = 1;
      continue;
    }
    if (input.dropped)
      bench.note(input.name + ": " + std::to_string(input.dropped) + " non-finite points left out");
    bench.runInput(input);
  }

  if (!bench.write(true)) status = 1;
  return status;
}
