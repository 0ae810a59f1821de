#pragma once
// A scratch directory per test process (test cases run in parallel, and so may two checkouts'
// suites), removed when the process ends.

#include <filesystem>
#include <string>

#include <unistd.h>

namespace pcl_ipd_test {

/// \brief `name` in this process's scratch directory for `suite`, which is made on first use.
inline std::filesystem::path scratchFile(const std::string& suite, const std::string& name) {
  namespace fs = std::filesystem;
  struct Dir {
    fs::path path;
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Dir dir{fs::temp_directory_path() /
                       ("pcl_ipd_test_" + suite + "_" + std::to_string(::getpid()))};
  fs::create_directories(dir.path);
  return dir.path / name;
}

} // namespace pcl_ipd_test
