#pragma once
/// \file bench_child.h
/// \brief One method on one input in a forked child process: its own peak memory, and a crash or
/// hang that cannot take the benchmark down.

#include "bench_methods.h"
#include "bench_quality.h"

#include <string>
#include <type_traits>

namespace pcl_ipd_bench {

struct Input;

/// What the child measured around the method, sent before the (slower) quality checks.
struct Measurement {
  static constexpr int kMaxStages = 8;
  bool ok = false;
  char error[256] = {}; ///< the exception text when !ok
  int stage_count = 0;
  struct {
    char name[16];
    double seconds;
  } stages[kMaxStages] = {};
  double total_seconds = 0;     ///< wall clock around Runner::run()
  long long baseline_bytes = 0; ///< resident set just before the run
  long long peak_bytes = 0;     ///< peak resident set during the run, minus the baseline
  bool peak_reset = false;      ///< /proc/self/clear_refs reset the peak before the run
};
static_assert(std::is_trivially_copyable<Measurement>::value, "Measurement goes through a pipe");

enum class Outcome {
  Ok,      ///< measured; quality may still be missing, see RunRecord::quality_problem
  Failed,  ///< the method threw (bad_alloc, "no mesh", ...) or the child exited unexpectedly
  Crashed, ///< killed by a signal
  Timeout, ///< killed after the time limit
};

struct RunRecord {
  Outcome outcome = Outcome::Failed;
  std::string detail; ///< e.g. "SIGSEGV", the exception text
  Measurement measurement;
  bool has_quality = false;
  std::string quality_problem; ///< why has_quality is false although outcome is Ok
  Quality quality;
};

/// Forks; the child converts the input for the method, resets its peak-memory counter, runs,
/// reports, then checks the mesh (fully, or only for the determinism check: full_check). The
/// method gets timeout_seconds, and the checks as long again. The caller must not have started
/// any threads (OpenMP included): only the child may.
RunRecord runIsolated(Method method, const Input& input, double timeout_seconds, bool full_check);

} // namespace pcl_ipd_bench
