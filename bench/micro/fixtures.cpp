#include "fixtures.h"

#include <pcl/search/kdtree.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <random>

namespace pcl_ipd_microbench {
namespace {

// The top 53 bits scaled by hand: std::uniform_real_distribution differs between standard
// libraries, and the baseline must mean the same input everywhere.
double unitUniform(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// One cached value per size; the map's nodes never move, so references stay valid.
template <class T, class Make>
const T& cached(std::map<std::size_t, T>& cache, std::size_t n, Make&& make) {
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, make(n)).first;
  return it->second;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr makeSphere(std::size_t n) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(n);
  std::mt19937_64 rng(0x5eed0f1b0ULL + n);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double nn = static_cast<double>(n);
  // Up to a tenth of the lattice spacing: breaks the lattice's exact ties (equal distances,
  // cocircular points) that a scan never has, without making the sampling uneven.
  const double jitter = 0.1 * std::sqrt(4.0 * M_PI / nn);
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * static_cast<double>(i) + 1.0) / nn;
    const double ring = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double lon = golden * static_cast<double>(i);
    const Eigen::Vector3d p(ring * std::cos(lon), ring * std::sin(lon), z);
    const Eigen::Vector3d east(-std::sin(lon), std::cos(lon), 0.0);
    const Eigen::Vector3d north = p.cross(east);
    const double du = jitter * (2.0 * unitUniform(rng) - 1.0);
    const double dv = jitter * (2.0 * unitUniform(rng) - 1.0);
    const Eigen::Vector3f q = (p + du * east + dv * north).normalized().cast<float>();
    (*cloud)[i] = pcl::PointXYZ(q.x(), q.y(), q.z());
  }
  return cloud;
}

std::vector<int> makeNeighbours(std::size_t n) {
  const auto& cloud = sphereCloud(n);
  pcl::search::KdTree<pcl::PointXYZ> tree(false);
  tree.setInputCloud(cloud);
  std::vector<int> lists(n * kWrapperStride, -1);
  pcl::Indices nn;
  std::vector<float> d2;
  for (std::size_t p = 0; p < n; ++p) {
    tree.nearestKSearch((*cloud)[p], kWrapperStride, nn, d2);
    std::copy_n(nn.begin(), std::min<std::size_t>(nn.size(), kWrapperStride),
                lists.begin() + p * kWrapperStride);
  }
  return lists;
}

} // namespace

const pcl::PointCloud<pcl::PointXYZ>::Ptr& sphereCloud(std::size_t n) {
  static std::map<std::size_t, pcl::PointCloud<pcl::PointXYZ>::Ptr> cache;
  return cached(cache, n, makeSphere);
}

const std::vector<Eigen::Vector3d>& spherePoints(std::size_t n) {
  static std::map<std::size_t, std::vector<Eigen::Vector3d>> cache;
  return cached(cache, n, [](std::size_t m) {
    std::vector<Eigen::Vector3d> pts;
    pts.reserve(m);
    for (const auto& p : *sphereCloud(m)) pts.emplace_back(p.x, p.y, p.z);
    return pts;
  });
}

const std::vector<int>& sphereNeighbours(std::size_t n) {
  static std::map<std::size_t, std::vector<int>> cache;
  return cached(cache, n, makeNeighbours);
}

pcl_ipd::EngineInput engineInput(std::size_t n) {
  pcl_ipd::EngineInput in;
  in.points = spherePoints(n);
  in.neighbours = sphereNeighbours(n);
  in.stride = kWrapperStride;
  return in;
}

const pcl_ipd::detail::PreparedCloud& preparedSphere(std::size_t n) {
  static std::map<std::size_t, pcl_ipd::detail::PreparedCloud> cache;
  return cached(cache, n, [](std::size_t m) {
    pcl_ipd::detail::PreparedCloud cloud;
    std::string message;
    // A sphere sample always has three distinct points; the message can only be empty.
    pcl_ipd::detail::prepareCloud(engineInput(m), kEngineK, cloud, message);
    return cloud;
  });
}

GrownPatch::GrownPatch(std::size_t n)
    : cloud(preparedSphere(n)), mesh(static_cast<int>(cloud.pos.size())),
      grid(std::max(1.0, cloud.median_reach), 2 * cloud.usable_count) {
  // A closed sphere of n points has 2n - 4 triangles: stopping at n leaves about half of it
  // meshed behind a front a few thousand edges long.
  const std::size_t target = cloud.usable_count;
  pcl_ipd::EngineCallbacks callbacks;
  callbacks.progress = [target](const pcl_ipd::Progress& p) { return p.triangles < target; };
  const pcl_ipd::Result r = pcl_ipd::triangulate(engineInput(n), pcl_ipd::Parameters(), callbacks);
  if (!r.cancelled || r.triangles.empty()) {
    error = "the growth was not stopped half-way: " + r.message;
    return;
  }
  std::vector<std::pair<int, int>> new_front;
  for (const auto& t : r.triangles) {
    const Eigen::Vector3d& a = cloud.pos[t[0]];
    const Eigen::Vector3d& b = cloud.pos[t[1]];
    const Eigen::Vector3d& c = cloud.pos[t[2]];
    const int id = mesh.addTriangle(t, (b - a).cross(c - a).normalized(), new_front);
    grid.insert(id, a, b, c);
  }
  for (int v = 0; v < mesh.vertexCount(); ++v)
    if (mesh.frontOut(v) >= 0) front.emplace_back(v, mesh.frontOut(v));
  if (front.empty()) error = "the half-grown patch has no front";
}

GrownPatch& grownPatch() {
  static GrownPatch patch(kPatchPoints);
  return patch;
}

std::vector<std::size_t> spreadPicks(std::size_t size, std::size_t count) {
  std::vector<std::size_t> picks;
  if (size <= count) {
    for (std::size_t i = 0; i < size; ++i) picks.push_back(i);
    return picks;
  }
  for (std::size_t i = 0; i < count; ++i) picks.push_back(i * size / count);
  return picks;
}

} // namespace pcl_ipd_microbench
