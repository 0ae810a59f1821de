#pragma once
/// \file machine_info.h
/// \brief What the report says about the machine and the build, read from /proc and the compiler.

#include <string>
#include <utility>
#include <vector>

namespace pcl_ipd_bench {

/// (label, value) pairs in report order: CPU, cores, RAM, OS, kernel, compiler, build, libraries.
std::vector<std::pair<std::string, std::string>> machineInfo();

/// The 1, 5 and 15 minute load averages, as /proc/loadavg has them.
std::string loadAverage();

/// Now, UTC, ISO 8601.
std::string utcNow();

} // namespace pcl_ipd_bench
