/// \file organized_bench.cpp
/// \brief `pcl_ipd_bench --organized`: organized clouds meshed on their grid by pcl::ImprovedIPD
/// beside pcl::OrganizedFastMesh, on the bundled RGB-D frames and simulated scans, as one
/// markdown table. Both run in this process on the same cloud; times are of reconstruct() alone
/// (polygons out), the median and the fastest of the repetitions.

#include "organized_bench.h"

#include "support/mesh_checker.h"
#include "support/scans.h"

#include <pcl_ipd/improved_ipd.h>

#include "cli_support.h"

#include <pcl/conversions.h>
#include <pcl/point_types.h>
#include <pcl/surface/organized_fast_mesh.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#ifndef PCL_IPD_SOURCE_DIR
#define PCL_IPD_SOURCE_DIR "."
#endif

namespace pcl_ipd_bench {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Polygons = std::vector<pcl::Vertices>;

struct Case {
  std::string name;
  Cloud::Ptr cloud;
};

struct Measured {
  double median = 0, fastest = 0;
  pcl_ipd_test::MeshReport mesh;
  std::size_t finite = 0, facing = 0;
  std::string note;
};

Measured measure(const Cloud& c, int repeat, const std::function<Polygons()>& run) {
  Measured m;
  std::vector<double> times;
  Polygons polygons;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    polygons = run();
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(times.begin(), times.end());
  m.median = times[times.size() / 2];
  m.fastest = times.front();
  pcl_ipd_test::Points pts(c.size());
  for (std::size_t p = 0; p < c.size(); ++p) {
    pts[p] = c[p].getVector3fMap().cast<double>();
    m.finite += pts[p].allFinite();
  }
  pcl_ipd_test::Triangles tris;
  tris.reserve(polygons.size());
  const Eigen::Vector3d sensor = c.sensor_origin_.head<3>().cast<double>();
  for (const auto& v : polygons) {
    tris.push_back({static_cast<int>(v.vertices[0]), static_cast<int>(v.vertices[1]),
                    static_cast<int>(v.vertices[2])});
    const auto& t = tris.back();
    const Eigen::Vector3d n = (pts[t[1]] - pts[t[0]]).cross(pts[t[2]] - pts[t[0]]);
    m.facing += n.dot(sensor - pts[t[0]]) > 0;
  }
  m.mesh = pcl_ipd_test::checkMesh(pts, tris);
  return m;
}

Cloud::Ptr fromScan(const pcl_ipd_test::ImageScan& s) {
  Cloud::Ptr c(new Cloud(s.width, s.height));
  for (std::size_t p = 0; p < s.points.size(); ++p)
    (*c)[p].getVector3fMap() = s.points[p].cast<float>();
  c->is_dense = false;
  return c;
}

std::vector<Case> cases() {
  std::vector<Case> out;
  const std::string root = std::string(PCL_IPD_SOURCE_DIR) + "/data/";
  for (const char* file : {"table_scene_mug_stereo_textured.pcd", "office1.pcd"}) {
    Cloud::Ptr c(new Cloud);
    pcl::PCLPointCloud2 blob;
    pcl_ipd_cli::LoadInfo info;
    const std::string problem = pcl_ipd_cli::loadCloud(root + file, blob, &info);
    if (!problem.empty()) {
      std::fprintf(stderr, "skipped %s: %s\n", file, problem.c_str());
      continue;
    }
    pcl::fromPCLPointCloud2(blob, *c);
    const auto& v = info.viewpoint;
    c->sensor_origin_ =
        Eigen::Vector4f(static_cast<float>(v.origin[0]), static_cast<float>(v.origin[1]),
                        static_cast<float>(v.origin[2]), 0.0f);
    c->sensor_orientation_ = Eigen::Quaternionf(
        static_cast<float>(v.orientation[0]), static_cast<float>(v.orientation[1]),
        static_cast<float>(v.orientation[2]), static_cast<float>(v.orientation[3]));
    out.push_back({file, c});
  }
  pcl_ipd_test::ScanFaults depth;
  depth.range_noise = 0.003;
  depth.dropout = 0.05;
  out.push_back({"simulated depth camera 640x480, 0.3 % range noise, 5 % dropouts",
                 fromScan(pcl_ipd_test::depthCameraScan(640, 480, 1, depth))});
  pcl_ipd_test::ScanFaults lidar;
  lidar.range_noise = 0.002;
  lidar.dropout = 0.05;
  out.push_back({"simulated LiDAR range image 64x2048, 0.2 % range noise, 5 % dropouts",
                 fromScan(pcl_ipd_test::lidarRangeImage(64, 2048, 2, lidar))});
  return out;
}

void row(const char* method, const Measured& m) {
  const auto& r = m.mesh;
  std::printf(
      "| %s | %.4f | %.4f | %.0f | %zu | %zu | %zu | %zu | %zu | %zu | %zu | %.2f | %.1f |\n",
      method, m.median, m.fastest, 1.0 / m.median, r.triangles, r.boundary_loops, r.components,
      r.non_manifold_vertices, r.non_manifold_edges, r.self_intersecting_pairs,
      r.degenerate_triangles, m.finite ? 100.0 * r.vertices_used / m.finite : 0.0,
      r.triangles ? 100.0 * m.facing / r.triangles : 0.0);
}

} // namespace

int runOrganizedBench(int argc, char** argv) {
  int repeat = 21;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--organized") == 0) continue;
    if (std::strcmp(argv[i], "--repeat") == 0 && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: %s --organized [--repeat N]\n", argv[0]);
      return 2;
    }
  }
  std::printf("## Organized clouds: ImprovedIPD on the grid beside OrganizedFastMesh\n\n");
  std::printf("reconstruct() alone, %d runs each, in one process (OpenMP threads: the "
              "machine's). OrganizedFastMesh: TRIANGLE_ADAPTIVE_CUT, setMaxEdgeLength(0.01, 0, "
              "0.02). ImprovedIPD: defaults. Loops, components and the rest by the tests' mesh "
              "checker.\n\n",
              repeat);
  for (const Case& k : cases()) {
    std::fprintf(stderr, "%s ...\n", k.name.c_str());
    std::printf("**%s** (%u x %u, ", k.name.c_str(), k.cloud->width, k.cloud->height);
    const Measured ofm = measure(*k.cloud, repeat, [&] {
      pcl::OrganizedFastMesh<pcl::PointXYZ> m;
      m.setInputCloud(k.cloud);
      m.setTriangulationType(pcl::OrganizedFastMesh<pcl::PointXYZ>::TRIANGLE_ADAPTIVE_CUT);
      m.setMaxEdgeLength(0.01f, 0.0f, 0.02f);
      Polygons p;
      m.reconstruct(p);
      return p;
    });
    std::string path;
    const Measured ours = measure(*k.cloud, repeat, [&] {
      pcl::ImprovedIPD<pcl::PointXYZ> m;
      m.setInputCloud(k.cloud);
      Polygons p;
      m.reconstruct(p);
      path = m.getRunSummary().method + " " + m.getRunSummary().projection;
      return p;
    });
    std::printf("%zu finite points; ours ran on the %s)\n\n", ofm.finite, path.c_str());
    std::printf("| method | median s | fastest s | frames/s | triangles | boundary loops | "
                "components | non-manifold vertices | non-manifold edges | self-intersecting "
                "pairs | degenerate | points used %% | facing the sensor %% |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    row("OrganizedFastMesh", ofm);
    row("ImprovedIPD", ours);
    std::printf("\ntime ratio ours / OrganizedFastMesh: %.2f (median), %.2f (fastest)\n\n",
                ours.median / ofm.median, ours.fastest / ofm.fastest);
    std::fflush(stdout);
  }
  return 0;
}

} // namespace pcl_ipd_bench
