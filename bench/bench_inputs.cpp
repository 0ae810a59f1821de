#include "bench_inputs.h"

#include "load_pcd.h"
#include "mesh_distance.h"

#include "support/mesh_checker.h"
#include "support/mesh_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <utility>

#ifndef PCL_IPD_SOURCE_DIR
#define PCL_IPD_SOURCE_DIR "."
#endif

namespace pcl_ipd_bench {
namespace {

std::string baseName(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string lowerExtension(const std::string& path) {
  const std::string base = baseName(path);
  const std::size_t dot = base.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : base.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// The PCL methods take float clouds; rounding here makes CGAL and the checks see those positions.
std::vector<Eigen::Vector3d> finiteAsFloat(const std::vector<Eigen::Vector3d>& in,
                                           std::size_t& dropped) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(in.size());
  for (const Eigen::Vector3d& p : in) {
    const Eigen::Vector3f f = p.cast<float>();
    if (f.allFinite())
      out.push_back(f.cast<double>());
    else
      ++dropped;
  }
  return out;
}

} // namespace

std::vector<std::string> knownShapes() {
  std::vector<std::string> names;
  for (const auto& entry : pcl_ipd_test::allSamplers()) names.push_back(entry.first);
  return names;
}

pcl_ipd_test::Sample sampleShape(const std::string& shape, std::size_t n,
                                 pcl_ipd_test::Sampling mode) {
  for (const auto& [name, sampler] : pcl_ipd_test::allSamplers(mode))
    if (name == shape) return sampler(n, kSampleSeed);
  return {};
}

std::string sizeLabel(std::size_t n) {
  if (n >= 1000000 && n % 1000000 == 0) return std::to_string(n / 1000000) + "M";
  if (n >= 1000 && n % 1000 == 0) return std::to_string(n / 1000) + "k";
  return std::to_string(n);
}

Input makeShapeInput(const pcl_ipd_test::Sample& clean, std::size_t requested, double noise) {
  pcl_ipd_test::Sample s = clean;
  if (noise > 0) pcl_ipd_test::addNoise(s, noise, kNoiseSeed);
  Input in;
  char sigma[32] = "";
  if (noise > 0) std::snprintf(sigma, sizeof(sigma), " σ=%g", noise);
  // Other samplings are families of their own: they group, and time out, apart from blue noise.
  const bool blue = s.sampling == pcl_ipd_test::Sampling::BlueNoise;
  in.family = blue ? s.name : s.name + " " + pcl_ipd_test::samplingName(s.sampling);
  in.name = in.family + " " + sizeLabel(requested) + sigma;
  in.sampled = true;
  in.requested = requested;
  in.noise = noise;
  in.points = finiteAsFloat(s.points, in.dropped);
  in.spacing = pcl_ipd_test::meanSpacing(in.points);
  const bool blended = s.name == "genus2" || s.name == "genus3";
  in.truth = blended ? "implicit surface, |f|/|grad f| (first order)" : "analytic surface";
  in.distance = s.distance;
  in.outward = s.outward;
  in.truth_genus = s.genus;
  in.truth_components = s.components;
  return in;
}

std::string loadFileInput(const std::string& path, Input& input) {
  input = Input();
  input.name = input.family = baseName(path);
  const std::string ext = lowerExtension(path);
  std::vector<Eigen::Vector3d> raw;
  std::vector<std::array<int, 3>> faces;
  if (ext == "off" || ext == "ply") {
    const bool ok = ext == "off" ? pcl_ipd_test::readOFF(path, raw, faces)
                                 : pcl_ipd_test::readPLY(path, raw, faces);
    if (!ok) return "cannot read '" + path + "' as " + ext;
  } else if (ext == "pcd") {
    const std::string problem = loadPcdPoints(path, raw, &input.sensor);
    if (!problem.empty()) return problem;
    input.scan = isScanFile(input.name);
  } else {
    return "'" + path + "': unknown extension (expected .ply, .off or .pcd)";
  }
  input.points = finiteAsFloat(raw, input.dropped);
  if (input.points.size() < 4) return "'" + path + "' has fewer than 4 finite points";
  input.spacing = pcl_ipd_test::meanSpacing(input.points);
  if (!faces.empty()) {
    const pcl_ipd_test::MeshReport t = pcl_ipd_test::checkMesh(raw, faces, false);
    input.truth_components = static_cast<int>(t.components);
    input.truth_genus =
        static_cast<int>((2 * static_cast<long>(t.components) - t.euler_characteristic -
                          static_cast<long>(t.boundary_loops)) /
                         2);
    // Shared by every child process after fork(); the grid is built once, in the parent.
    auto truth = std::make_shared<MeshDistance>(std::move(raw), std::move(faces));
    if (truth->triangleCount() > 0) {
      input.truth = "the file's own mesh";
      input.distance = [truth](const Eigen::Vector3d& p) { return (*truth)(p); };
      // The shipped meshes are oriented outward, so this tells triangles turned inward.
      input.outward = [truth](const Eigen::Vector3d& p) { return truth->nearestNormal(p); };
    }
  }
  return {};
}

bool isScanFile(const std::string& base_name) {
  return base_name == "lidar_sweep.pcd" || base_name == "lidar_sweep2.pcd" ||
         base_name == "milk.pcd";
}

std::vector<std::string> shippedFiles() {
  const std::string root = PCL_IPD_SOURCE_DIR;
  std::vector<std::string> files = {root + "/data/bun_zipper.ply"};
  for (const char* name : {"3holes", "fertility", "bunny", "fandisk", "camelhead"})
    files.push_back(root + "/test/data/" + name + ".off");
  files.push_back(root + "/data/lidar_sweep.pcd");
  // Real scans without ground truth: a partial scan, a raw range scan, a second LiDAR sweep.
  files.push_back(root + "/test/data/milk.pcd");
  files.push_back(root + "/data/bun045.ply");
  files.push_back(root + "/data/lidar_sweep2.pcd");
  return files;
}

} // namespace pcl_ipd_bench
