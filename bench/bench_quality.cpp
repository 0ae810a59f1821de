#include "bench_quality.h"

#include "bench_inputs.h"

#include "support/mesh_checker.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

namespace pcl_ipd_bench {
namespace {

// FNV-1a over the indices in order: two runs that made the same triangles in the same order
// agree; anything else (another triangle, another order) almost surely does not.
std::uint64_t hashTriangles(const std::vector<std::array<int, 3>>& triangles) {
  std::uint64_t h = 1469598103934665603ull;
  for (const auto& t : triangles)
    for (int v : t) {
      auto u = static_cast<std::uint32_t>(v);
      for (int b = 0; b < 4; ++b, u >>= 8) h = (h ^ (u & 0xFFu)) * 1099511628211ull;
    }
  return h;
}

// Order-independent: each triangle rotated to start at its smallest index (keeping its
// orientation), mixed into 64 bits, and summed. Tells "the same mesh, listed in another order"
// apart from "another mesh" when two repetitions disagree.
std::uint64_t hashTriangleSet(const std::vector<std::array<int, 3>>& triangles) {
  std::uint64_t sum = 0;
  for (std::array<int, 3> t : triangles) {
    while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
    std::uint64_t h = 0;
    for (int v : t) {
      h = (h ^ static_cast<std::uint32_t>(v)) * 0x9E3779B97F4A7C15ull;
      h ^= h >> 29;
    }
    sum += h;
  }
  return sum;
}

// One-sided, mesh to truth: how far the surface the method made strays from the true one.
// Vertices are left out (they are input points, on the truth up to the noise); the mean weighs
// each triangle by its area so that many small triangles do not outvote a few large ones.
void measureDistance(const Input& input, const std::vector<std::array<int, 3>>& triangles,
                     Quality& q) {
  static const double kSamples[kDistanceSamplesPerTriangle][3] = {
      {1.0 / 3, 1.0 / 3, 1.0 / 3}, {0.5, 0.5, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}};
  const long n = static_cast<long>(input.points.size());
  double weighted = 0, area_sum = 0, worst = 0;
  for (const auto& t : triangles) {
    if (std::any_of(t.begin(), t.end(), [n](int v) { return v < 0 || v >= n; })) continue;
    const Eigen::Vector3d& a = input.points[t[0]];
    const Eigen::Vector3d& b = input.points[t[1]];
    const Eigen::Vector3d& c = input.points[t[2]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    double sum = 0;
    for (const auto& w : kSamples) {
      const double d = input.distance(w[0] * a + w[1] * b + w[2] * c);
      sum += d;
      worst = std::max(worst, d);
    }
    weighted += area * sum / kDistanceSamplesPerTriangle;
    area_sum += area;
  }
  const double unit = input.spacing > 0 ? input.spacing : 1.0;
  q.has_distance = true;
  q.distance_mean = area_sum > 0 ? weighted / area_sum / unit : 0.0;
  q.distance_max = worst / unit;
}

} // namespace

namespace {

// A scan's triangles against its sensor, with the library's back-face limit (docs/algorithm.md
// §4 rule 10): those facing away as oriented, and, whatever way a component was turned, those
// facing against most of their component's.
void measureFacing(const Input& input, const std::vector<std::array<int, 3>>& triangles,
                   Quality& q) {
  q.has_sensor = true;
  const int np = static_cast<int>(input.points.size());
  std::vector<int> parent(input.points.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto root = [&parent](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  std::vector<int> facing(triangles.size(), 0); // +1 towards, -1 away, 0 edge-on or invalid
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    if (std::any_of(tri.begin(), tri.end(), [np](int v) { return v < 0 || v >= np; })) continue;
    parent[root(tri[1])] = root(tri[0]);
    parent[root(tri[2])] = root(tri[0]);
    const Eigen::Vector3d &a = input.points[tri[0]], &b = input.points[tri[1]],
                          &c = input.points[tri[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a), ray = input.sensor - (a + b + c) / 3.0;
    const double limit = 0.3 * n.norm() * ray.norm();
    facing[t] = n.dot(ray) > limit ? 1 : n.dot(ray) < -limit ? -1 : 0;
  }
  std::vector<long long> balance(input.points.size(), 0);
  std::size_t away = 0, judged = 0;
  for (std::size_t t = 0; t < triangles.size(); ++t)
    if (facing[t] != 0) {
      balance[root(triangles[t][0])] += facing[t];
      away += facing[t] < 0;
      ++judged;
    }
  std::size_t folded = 0;
  for (std::size_t t = 0; t < triangles.size(); ++t)
    if (facing[t] != 0) {
      const long long b = balance[root(triangles[t][0])];
      folded += b != 0 && (facing[t] > 0) != (b > 0);
    }
  q.back_face_fraction = triangles.empty() ? 0.0 : static_cast<double>(away) / triangles.size();
  q.folded_fraction = judged ? static_cast<double>(folded) / judged : 0.0;
}

} // namespace

Quality measureQuality(const Input& input, const std::vector<std::array<int, 3>>& triangles,
                       bool full) {
  const auto start = std::chrono::steady_clock::now();
  Quality q;
  q.triangles = triangles.size();
  q.hash = hashTriangles(triangles);
  q.set_hash = hashTriangleSet(triangles);
  if (!full) return q;
  q.full = true;
  const pcl_ipd_test::MeshReport r = pcl_ipd_test::checkMesh(input.points, triangles, true);
  q.triangles = r.triangles;
  q.vertices_used = r.vertices_used;
  q.components = r.components;
  q.boundary_loops = r.boundary_loops;
  q.boundary_edges = r.boundary_edges;
  q.non_manifold_edges = r.non_manifold_edges;
  q.non_manifold_vertices = r.non_manifold_vertices;
  q.inconsistent_edges = r.inconsistent_edges;
  q.self_intersecting_pairs = r.self_intersecting_pairs;
  q.degenerate_triangles = r.degenerate_triangles;
  q.duplicate_triangles = r.duplicate_triangles;
  q.out_of_range_indices = r.out_of_range_indices;
  q.euler_characteristic = r.euler_characteristic;
  q.min_angle_deg = r.min_angle_deg;
  q.share_below_10deg = r.share_below_10deg;
  q.clean_manifold = r.isCleanManifold();
  if (input.outward) {
    q.has_outward = true;
    q.outward_fraction = pcl_ipd_test::outwardFraction(input.points, triangles, input.outward);
  }
  if (input.scan) measureFacing(input, triangles, q);
  if (input.distance) measureDistance(input, triangles, q);
  q.check_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return q;
}

} // namespace pcl_ipd_bench
