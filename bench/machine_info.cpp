#include "machine_info.h"

#include <pcl/pcl_config.h> // the version macros only

#include <Eigen/Core>

#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <set>

namespace pcl_ipd_bench {
namespace {

/// The value after the first "key<spaces>:" line of a /proc-style file; empty when absent.
std::string procValue(const char* path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.compare(0, key.size(), key) != 0) continue;
    const std::size_t colon = line.find(':', key.size());
    if (colon == std::string::npos || line.find_first_not_of(" \t", key.size()) != colon) continue;
    const std::size_t start = line.find_first_not_of(" \t", colon + 1);
    return start == std::string::npos ? "" : line.substr(start);
  }
  return {};
}

std::string osName() {
  std::ifstream in("/etc/os-release");
  std::string line;
  while (std::getline(in, line))
    if (line.compare(0, 12, "PRETTY_NAME=") == 0) {
      std::string v = line.substr(12);
      if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
      return v;
    }
  return "unknown";
}

// Physical cores: distinct (physical id, core id) pairs; VMs often show one per logical CPU.
std::string coreCount() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, physical;
  std::set<std::string> cores;
  int logical = 0;
  while (std::getline(in, line)) {
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, line.find_last_not_of(" \t", colon - 1) + 1);
    const std::string value = line.substr(std::min(line.size(), colon + 2));
    if (key == "processor") ++logical;
    if (key == "physical id") physical = value;
    if (key == "core id") cores.insert(physical + "/" + value);
  }
  const long online = ::sysconf(_SC_NPROCESSORS_ONLN);
  std::string text = std::to_string(online > 0 ? online : logical) + " logical";
  if (!cores.empty()) text += ", " + std::to_string(cores.size()) + " physical";
  return text;
}

std::string memoryTotal() {
  const std::string kb = procValue("/proc/meminfo", "MemTotal");
  if (kb.empty()) return "unknown";
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f GiB", std::atof(kb.c_str()) / (1024.0 * 1024.0));
  return text;
}

std::string compiler() {
#if defined(__clang__)
  return std::string("Clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("GCC ") + __VERSION__;
#else
  return "unknown";
#endif
}

} // namespace

std::vector<std::pair<std::string, std::string>> machineInfo() {
  std::vector<std::pair<std::string, std::string>> info;
  const std::string cpu = procValue("/proc/cpuinfo", "model name");
  info.emplace_back("CPU", cpu.empty() ? "unknown" : cpu);
  info.emplace_back("cores", coreCount());
  info.emplace_back("RAM", memoryTotal());
  info.emplace_back("OS", osName());
  utsname u{};
  if (::uname(&u) == 0) info.emplace_back("kernel", std::string(u.sysname) + " " + u.release);
  info.emplace_back("compiler", compiler());
#ifdef NDEBUG
  info.emplace_back("build", "optimised, NDEBUG");
#else
  info.emplace_back("build", "assertions on (not a Release build: timings mean little)");
#endif
  info.emplace_back("PCL", PCL_VERSION_PRETTY);
  info.emplace_back("Eigen", std::to_string(EIGEN_WORLD_VERSION) + "." +
                                 std::to_string(EIGEN_MAJOR_VERSION) + "." +
                                 std::to_string(EIGEN_MINOR_VERSION));
#if defined(PCL_IPD_BENCH_HAVE_CGAL) && defined(PCL_IPD_BENCH_CGAL_VERSION)
  info.emplace_back("CGAL", PCL_IPD_BENCH_CGAL_VERSION);
#elif defined(PCL_IPD_BENCH_HAVE_CGAL)
  info.emplace_back("CGAL", "yes (version unknown)");
#else
  info.emplace_back("CGAL", "not built in");
#endif
  return info;
}

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  if (!(in >> one >> five >> fifteen)) return "unknown";
  return one + " " + five + " " + fifteen;
}

std::string utcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

} // namespace pcl_ipd_bench
