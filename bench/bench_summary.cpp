#include "bench_summary.h"

#include "bench_inputs.h"

#include <algorithm>

namespace pcl_ipd_bench {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

} // namespace

std::string outcomeText(const RunRecord& r) {
  switch (r.outcome) {
  case Outcome::Ok:
    return "ok";
  case Outcome::Failed:
    return "failed: " + r.detail;
  case Outcome::Crashed:
    return "crashed (" + r.detail + ")";
  case Outcome::Timeout:
    return "timeout (" + r.detail + ")";
  }
  return "?";
}

InputInfo InputInfo::of(const Input& in) {
  InputInfo i;
  i.name = in.name;
  i.family = in.family;
  i.truth = in.truth;
  i.sampled = in.sampled;
  i.requested = in.requested;
  i.noise = in.noise;
  i.points = in.points.size();
  i.spacing = in.spacing;
  i.dropped = in.dropped;
  i.has_outward = static_cast<bool>(in.outward);
  i.truth_genus = in.truth_genus;
  i.truth_components = in.truth_components;
  return i;
}

Summary summarize(const Row& row) {
  Summary s;
  if (!row.skipped.empty()) {
    s.status = "skipped: " + row.skipped;
    return s;
  }
  std::vector<double> totals, peaks;
  std::map<std::string, std::vector<double>> stages;
  for (std::size_t r = 0; r < row.runs.size(); ++r) {
    const RunRecord& run = row.runs[r];
    if (run.outcome != Outcome::Ok) {
      s.status = outcomeText(run);
      if (r > 0) s.status += " in run " + std::to_string(r + 1);
      continue;
    }
    ++s.finished;
    const Measurement& m = run.measurement;
    totals.push_back(m.total_seconds);
    peaks.push_back(static_cast<double>(m.peak_bytes));
    s.peak_reset = s.peak_reset && m.peak_reset;
    for (int k = 0; k < m.stage_count; ++k) stages[m.stages[k].name].push_back(m.stages[k].seconds);
    if (!s.quality && run.has_quality && run.quality.full) s.quality = &run.quality;
    if (!run.has_quality && s.quality_problem.empty()) s.quality_problem = run.quality_problem;
  }
  if (s.quality) s.quality_problem.clear(); // a later repetition's hash check does not matter
  s.ok = s.finished > 0 && s.finished == static_cast<int>(row.runs.size());
  if (s.ok) s.status = "ok";
  if (s.status.empty()) s.status = "not run";
  const RunRecord* first = nullptr;
  int compared = 0;
  bool same_list = true, same_set = true;
  for (const RunRecord& run : row.runs) {
    if (run.outcome != Outcome::Ok || !run.has_quality) continue;
    if (!first) {
      first = &run;
      continue;
    }
    ++compared;
    same_list = same_list && run.quality.hash == first->quality.hash &&
                run.quality.triangles == first->quality.triangles;
    same_set = same_set && run.quality.set_hash == first->quality.set_hash &&
               run.quality.triangles == first->quality.triangles;
  }
  if (compared) s.deterministic = same_list ? "yes" : same_set ? "order" : "no";
  if (!totals.empty()) {
    s.total = median(totals);
    s.total_min = *std::min_element(totals.begin(), totals.end());
    s.total_max = *std::max_element(totals.begin(), totals.end());
    s.peak_bytes = median(peaks);
  }
  for (const auto& [name, values] : stages) s.stages[name] = median(values);
  return s;
}

std::vector<std::string> repetitionWarnings(const Row& row) {
  std::vector<std::string> out;
  const RunRecord* first = nullptr;
  for (std::size_t r = 0; r < row.runs.size(); ++r) {
    const RunRecord& run = row.runs[r];
    if (run.outcome != Outcome::Ok || !run.has_quality) continue;
    if (!first) {
      first = &run;
      continue;
    }
    const Quality& a = first->quality;
    const Quality& b = run.quality;
    if (a.hash == b.hash && a.triangles == b.triangles) continue;
    const bool reordered = a.set_hash == b.set_hash && a.triangles == b.triangles;
    const std::string what =
        reordered ? "listed the same triangles in another order (the mesh is deterministic, its "
                    "output order is not)"
                  : "made " + std::to_string(b.triangles) + " triangles, other than run 1's " +
                        std::to_string(a.triangles) + ": not deterministic";
    out.push_back(row.input.name + ", " + methodName(row.method) + ": run " +
                  std::to_string(r + 1) + " " + what);
  }
  return out;
}

} // namespace pcl_ipd_bench
