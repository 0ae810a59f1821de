#pragma once
/// \file bench_format.h
/// \brief Number formatting shared by the markdown and CSV writers.

#include <cstdio>
#include <string>

namespace pcl_ipd_bench {

inline std::string format(const char* fmt, double v) {
  char text[64];
  std::snprintf(text, sizeof(text), fmt, v);
  return text;
}

/// Three significant digits or so, never scientific: timings span 1 ms to 10 min.
inline std::string seconds(double s) {
  return format(s >= 100 ? "%.0f" : s >= 10 ? "%.1f" : s >= 1 ? "%.2f" : "%.3f", s);
}

} // namespace pcl_ipd_bench
