// libFuzzer target: bytes -> a file -> pcl_ipd_cli::readPCD and readPLY. Fails on a crash, a
// sanitizer report, an error message that is not one line naming the file, or a cloud whose
// layout disagrees with its data size.

#include <cloud_reader.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

namespace {

std::string scratch(const char* ext) {
  return "/tmp/pcl_ipd_fuzz_" + std::to_string(getpid()) + ext;
}

void check(const std::string& path, const std::string& problem, const pcl::PCLPointCloud2& c) {
  if (!problem.empty()) {
    if (problem.find('\n') != std::string::npos || problem.find(path) == std::string::npos) {
      std::fprintf(stderr, "unclear message: %s\n", problem.c_str());
      std::abort();
    }
    return;
  }
  const std::size_t points = static_cast<std::size_t>(c.width) * c.height;
  if (c.data.size() != points * c.point_step || c.row_step != c.width * c.point_step) {
    std::fprintf(stderr, "layout does not match the data\n");
    std::abort();
  }
  for (const auto& f : c.fields)
    if (f.offset >= c.point_step && points > 0) {
      std::fprintf(stderr, "field %s outside the point\n", f.name.c_str());
      std::abort();
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string pcd = scratch(".pcd"), ply = scratch(".ply");
  for (const std::string* path : {&pcd, &ply}) {
    std::FILE* f = std::fopen(path->c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  pcl::PCLPointCloud2 cloud;
  check(pcd, pcl_ipd_cli::readPCD(pcd, cloud), cloud);
  pcl::PCLPointCloud2 mesh;
  std::size_t faces = 0;
  check(ply, pcl_ipd_cli::readPLY(ply, mesh, &faces), mesh);
  return 0;
}
