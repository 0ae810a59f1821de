/// \file pcl_ipd_bench.cpp
/// \brief Times pcl::ImprovedIPD on sampled spheres and on given files; prints a markdown table.

#include "cli_support.h"
#include "gp3_baseline.h"

#include <pcl_ipd/improved_ipd.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace {

constexpr double kDegree = M_PI / 180.0;

struct Options {
  std::vector<std::size_t> sizes{10000, 100000, 1000000};
  int repeat = 1;
  pcl_ipd::Parameters params; // only k and theta are exposed; the rest stay at the defaults
  std::vector<std::string> files;
  bool gp3 = false; ///< also run PCL's greedy projection (with normal estimation) on each input
};

void printUsage(std::FILE* out) {
  const pcl_ipd::Parameters d;
  std::fprintf(out,
               "Usage: pcl_ipd_bench [options] [file.{pcd,ply} ...]\n"
               "\n"
               "Triangulates spheres sampled with N near-uniform points and the given files with\n"
               "pcl::ImprovedIPD<pcl::PointXYZ>, and prints a markdown table of counts and\n"
               "stage times in seconds.\n"
               "\n"
               "Options:\n"
               "  --sizes N,N,...   sphere sizes, 'none' for no spheres"
               " (default: 10000,100000,1000000)\n"
               "  --repeat R        runs per input; times are medians (default: 1)\n"
               "  --k <int>         nearest neighbours, >= 3 (default: %d)\n"
               "  --theta <deg>     influence region angle, in [0, 90) (default: %g)\n"
               "  --gp3             also run NormalEstimationOMP + GreedyProjectionTriangulation\n"
               "                    and print both methods side by side\n"
               "  -h, --help        print this help and exit\n",
               d.k_nearest, d.theta / kDegree);
}

[[noreturn]] void usageError(const std::string& message) {
  pcl::console::print_error("%s (see --help)\n", message.c_str());
  std::exit(2);
}

double parseNumber(const std::string& option, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    usageError(option + " expects a number, got '" + text + "'");
  return v;
}

int parseInt(const std::string& option, const std::string& text) {
  const double v = parseNumber(option, text);
  if (v != std::floor(v) || std::fabs(v) > 1e9)
    usageError(option + " expects an integer, got '" + text + "'");
  return static_cast<int>(v);
}

Options parseArguments(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usageError(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "-h" || arg == "--help") {
      printUsage(stdout);
      std::exit(0);
    } else if (arg == "--sizes") {
      const std::string list = value();
      o.sizes.clear();
      if (list == "none") continue;
      std::size_t start = 0;
      while (start <= list.size()) {
        const std::size_t comma = std::min(list.find(',', start), list.size());
        const int n = parseInt(arg, list.substr(start, comma - start));
        if (n < 4) usageError("--sizes: a sphere needs at least 4 points");
        o.sizes.push_back(static_cast<std::size_t>(n));
        start = comma + 1;
      }
    } else if (arg == "--gp3") {
      o.gp3 = true;
    } else if (arg == "--repeat") {
      o.repeat = parseInt(arg, value());
      if (o.repeat < 1) usageError("--repeat must be at least 1");
    } else if (arg == "--k") {
      o.params.k_nearest = parseInt(arg, value());
      if (o.params.k_nearest < 3) usageError("--k must be at least 3");
    } else if (arg == "--theta") {
      const double deg = parseNumber(arg, value());
      if (!(deg >= 0.0 && deg < 90.0)) usageError("--theta must be in [0, 90) degrees");
      o.params.theta = deg * kDegree;
    } else if (arg.size() > 1 && arg[0] == '-') {
      usageError("unknown option '" + arg + "'");
    } else {
      o.files.push_back(arg);
    }
  }
  return o;
}

/// Uniform in [0, 1) from the top 53 bits: unlike std::uniform_real_distribution, the same on
/// every standard library, so the sampled spheres are identical everywhere.
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// Fibonacci lattice on the unit sphere, each point moved tangentially by up to 10% of the
/// lattice spacing: near-uniform like a scan, yet without the lattice's exact symmetries.
pcl::PointCloud<pcl::PointXYZ>::Ptr sampleSphere(std::size_t n) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(n);
  std::mt19937_64 rng(0x1b5e5eedULL ^ n);
  const double golden_angle = M_PI * (3.0 - std::sqrt(5.0));
  const double jitter = 0.1 * std::sqrt(4.0 * M_PI / static_cast<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * static_cast<double>(i) + 1.0) / static_cast<double>(n);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden_angle * static_cast<double>(i);
    const Eigen::Vector3d p(r * std::cos(phi), r * std::sin(phi), z);
    const Eigen::Vector3d east(-std::sin(phi), std::cos(phi), 0.0);
    const Eigen::Vector3d north = p.cross(east);
    const double a = jitter * (2.0 * uniform01(rng) - 1.0);
    const double b = jitter * (2.0 * uniform01(rng) - 1.0);
    const Eigen::Vector3f q = (p + a * east + b * north).normalized().cast<float>();
    (*cloud)[i].x = q.x();
    (*cloud)[i].y = q.y();
    (*cloud)[i].z = q.z();
  }
  return cloud;
}

struct Sample {
  std::size_t triangles = 0;
  std::size_t usable = 0;
  std::size_t used = 0;
  int components = 0;
  std::size_t loops = 0;
  pcl_ipd::StageTimes times;
  double total = 0;
  std::vector<pcl::Vertices> polygons;
};

Sample runOnce(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
               const pcl_ipd::Parameters& params) {
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  ipd.setParameters(params);
  ipd.setInputCloud(cloud);
  std::vector<pcl::Vertices> polygons;
  const auto start = std::chrono::steady_clock::now();
  ipd.reconstruct(polygons);
  Sample s;
  s.total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  s.triangles = polygons.size();
  s.polygons = std::move(polygons);
  s.components = ipd.getNumberOfComponents();
  s.loops = ipd.getBoundaryLoops().size();
  s.times = ipd.getRunSummary().times;
  for (const int state : ipd.getPointStates()) {
    const auto st = static_cast<pcl_ipd::PointState>(state);
    if (st != pcl_ipd::PointState::None) ++s.usable;
    if (st == pcl_ipd::PointState::Boundary || st == pcl_ipd::PointState::Fixed) ++s.used;
  }
  return s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

void printHeader() {
  std::printf("| input | points | triangles | used %% | components | boundary loops | "
              "neighbours [s] | preparation [s] | growth [s] | holes [s] | total [s] |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::fflush(stdout);
}

std::vector<std::string> comparison; // rows printed after the main table

void compare(const std::string& label, const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
             const Sample& ipd, double ipd_total, const Options& o) {
  std::vector<pcl_ipd_bench::Gp3Run> runs;
  for (int r = 0; r < o.repeat; ++r) runs.push_back(pcl_ipd_bench::runGp3(cloud));
  std::vector<double> normals, mesh, total;
  for (const auto& g : runs) {
    normals.push_back(g.normals_seconds);
    mesh.push_back(g.mesh_seconds);
    total.push_back(g.normals_seconds + g.mesh_seconds);
  }
  const auto row = [&](const char* method, const std::vector<pcl::Vertices>& polygons,
                       double t_normals, double t_mesh, double t_total) {
    const pcl_ipd_bench::EdgeCounts e = pcl_ipd_bench::countEdges(polygons);
    char line[512];
    std::snprintf(
        line, sizeof(line), "| %s | %s | %zu | %zu | %.2f | %zu | %zu | %zu | %s | %.3f | %.3f |",
        label.c_str(), method, cloud->size(), polygons.size(),
        100.0 * static_cast<double>(e.vertices_used) / static_cast<double>(cloud->size()),
        e.boundary, e.non_manifold, e.inconsistent,
        t_normals < 0 ? "–" : std::to_string(t_normals).substr(0, 5).c_str(), t_mesh, t_total);
    comparison.push_back(line);
  };
  row("ImprovedIPD", ipd.polygons, -1, ipd_total, ipd_total);
  row("GP3 + normals", runs.front().polygons, median(normals), median(mesh), median(total));
}

void bench(const std::string& label, const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
           const Options& o) {
  std::vector<Sample> runs;
  for (int r = 0; r < o.repeat; ++r) {
    std::fprintf(stderr, "%s: run %d/%d ...\n", label.c_str(), r + 1, o.repeat);
    runs.push_back(runOnce(cloud, o.params));
    const Sample& first = runs.front();
    const Sample& last = runs.back();
    if (last.triangles != first.triangles || last.used != first.used ||
        last.components != first.components || last.loops != first.loops)
      pcl::console::print_warn("%s: run %d differs from run 1 (%zu vs %zu triangles): the "
                               "result is not deterministic\n",
                               label.c_str(), r + 1, last.triangles, first.triangles);
  }
  auto med = [&runs](auto member) {
    std::vector<double> v;
    for (const auto& s : runs) v.push_back(member(s));
    return median(v);
  };
  const Sample& s = runs.front();
  if (o.gp3) compare(label, cloud, s, med([](const Sample& x) { return x.total; }), o);
  std::printf("| %s | %zu | %zu | %.2f | %d | %zu | %.3f | %.3f | %.3f | %.3f | %.3f |\n",
              label.c_str(), cloud->size(), s.triangles,
              s.usable ? 100.0 * static_cast<double>(s.used) / static_cast<double>(s.usable) : 0.0,
              s.components, s.loops, med([](const Sample& x) { return x.times.neighbours; }),
              med([](const Sample& x) { return x.times.preparation; }),
              med([](const Sample& x) { return x.times.growth; }),
              med([](const Sample& x) { return x.times.holes; }),
              med([](const Sample& x) { return x.total; }));
  std::fflush(stdout);
}

} // namespace

int main(int argc, char** argv) {
  const Options o = parseArguments(argc, argv);
  std::fprintf(stderr, "k = %d, theta = %g deg, repeat = %d\n", o.params.k_nearest,
               o.params.theta / kDegree, o.repeat);
  printHeader();
  for (const std::size_t n : o.sizes) bench("sphere " + std::to_string(n), sampleSphere(n), o);

  int status = 0;
  for (const std::string& path : o.files) {
    pcl::PCLPointCloud2 blob;
    std::string problem = pcl_ipd_cli::loadCloud(path, blob);
    const pcl_ipd_cli::FieldLayout layout = pcl_ipd_cli::findFields(blob);
    if (problem.empty() && !layout.hasXYZ())
      problem =
          "'" + path + "' has no x, y and z fields (it has: " + pcl_ipd_cli::fieldNames(blob) + ")";
    if (problem.empty() && blob.width * blob.height == 0) problem = "'" + path + "' is empty";
    if (!problem.empty()) {
      pcl::console::print_error("%s; skipped\n", problem.c_str());
      status = 1;
      continue;
    }
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    pcl_ipd_cli::toPointCloud(blob, layout, *cloud);
    const std::size_t slash = path.find_last_of('/');
    bench(slash == std::string::npos ? path : path.substr(slash + 1), cloud, o);
  }
  if (!comparison.empty()) {
    std::printf("\n| input | method | points | triangles | points used %% | boundary edges | "
                "non-manifold edges | inconsistent edges | normals [s] | mesh [s] | total [s] |\n");
    std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const auto& line : comparison) std::printf("%s\n", line.c_str());
  }
  return status;
}
