#pragma once
/// \file bench_summary.h
/// \brief Repetitions of one method on one input, reduced to what the report shows.

#include "bench_child.h"
#include "bench_methods.h"

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace pcl_ipd_bench {

struct Input;

/// An Input without its points: what the report needs once the runs are done.
struct InputInfo {
  std::string name, family, truth;
  bool sampled = false;
  std::size_t requested = 0;
  double noise = 0;
  std::size_t points = 0;
  double spacing = 0;
  std::size_t dropped = 0;
  bool has_outward = false;
  int truth_genus = -1, truth_components = -1; ///< -1: unknown
  static InputInfo of(const Input& input);
};

struct Row {
  InputInfo input;
  Method method = Method::Ipd;
  std::vector<RunRecord> runs; ///< one per repetition, up to the first that did not finish
  std::string skipped;         ///< why the method was not run on this input, if it was not
};

struct Summary {
  std::string status; ///< "ok", "timeout (> 600 s)", "crashed (SIGSEGV)", "skipped: ..."
  bool ok = false;    ///< every repetition finished
  int finished = 0;   ///< repetitions that finished
  /// Over the finished repetitions: "yes" (the same triangle list), "order" (the same triangles
  /// listed in another order), "no" (other triangles), empty for a single repetition.
  std::string deterministic;
  double total = 0, total_min = 0, total_max = 0; ///< seconds, median / min / max
  std::map<std::string, double> stages;           ///< median seconds per stage name
  double peak_bytes = 0;                          ///< median
  bool peak_reset = true;           ///< the peak counter could be reset before every run
  const Quality* quality = nullptr; ///< of the first repetition that has one, else null
  std::string quality_problem;
};

Summary summarize(const Row& row);

/// "ok", "failed: why", "crashed (SIGSEGV)" or "timeout (> 600 s)".
std::string outcomeText(const RunRecord& run);

/// The differences between the repetitions of row, empty when they agree.
std::vector<std::string> repetitionWarnings(const Row& row);

} // namespace pcl_ipd_bench
