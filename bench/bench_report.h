#pragma once
/// \file bench_report.h
/// \brief The markdown report: machine, methods, how it is measured, overview and per-input tables.

#include "bench_options.h"
#include "bench_summary.h"

#include <string>
#include <vector>

namespace pcl_ipd_bench {

struct ReportContext {
  const Options* options = nullptr;
  std::string started, finished;      ///< UTC
  std::string load_started, load_now; ///< load averages, so that a loaded machine shows
  std::vector<std::string> notes;     ///< about the inputs: files skipped, points dropped
  bool complete = false;              ///< false while the run is still going
};

std::string renderMarkdown(const ReportContext& context, const std::vector<Row>& rows);

/// Writes through a temporary file and a rename, so a reader never sees half a report.
/// \return an empty string on success, else what went wrong.
std::string writeFileAtomically(const std::string& path, const std::string& content);

} // namespace pcl_ipd_bench
