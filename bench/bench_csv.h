#pragma once
/// \file bench_csv.h
/// \brief The CSV form of the results: one row per input and method, every metric.

#include "bench_summary.h"

#include <string>
#include <utility>
#include <vector>

namespace pcl_ipd_bench {

std::string renderCsv(const std::vector<Row>& rows);

/// (column, meaning) for every CSV column, in order; the markdown report lists them too.
std::vector<std::pair<std::string, std::string>> csvColumns();

} // namespace pcl_ipd_bench
