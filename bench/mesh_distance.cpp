#include "mesh_distance.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace pcl_ipd_bench {
namespace {

using Vec3 = Eigen::Vector3d;

double pointSegmentDistanceSquared(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).squaredNorm();
}

// Cells per triangle the grid may hold at most, on average: it bounds the memory for meshes with
// a few huge triangles, which would otherwise make the cells tiny relative to the bounding box.
constexpr double kMaxCellsPerTriangle = 8.0;

} // namespace

double pointTriangleDistanceSquared(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 > 0) {
    const Vec3 q = p - ((p - a).dot(n) / n2) * n;
    if ((b - a).cross(q - a).dot(n) >= 0 && (c - b).cross(q - b).dot(n) >= 0 &&
        (a - c).cross(q - c).dot(n) >= 0)
      return (p - q).squaredNorm();
  }
  // The projection is outside (or there is no plane): the nearest point is on the border.
  return std::min({pointSegmentDistanceSquared(p, a, b), pointSegmentDistanceSquared(p, b, c),
                   pointSegmentDistanceSquared(p, c, a)});
}

MeshDistance::MeshDistance(std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles)
    : vertices_(std::move(vertices)) {
  const long nv = static_cast<long>(vertices_.size());
  for (const auto& t : triangles) {
    const bool in_range = std::all_of(t.begin(), t.end(), [nv](int v) { return v >= 0 && v < nv; });
    if (in_range && t[0] != t[1] && t[1] != t[2] && t[0] != t[2] && vertices_[t[0]].allFinite() &&
        vertices_[t[1]].allFinite() && vertices_[t[2]].allFinite())
      triangles_.push_back(t);
  }
  stamp_.assign(triangles_.size(), 0);
  if (triangles_.empty()) {
    cell_start_.assign(2, 0);
    return;
  }

  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  double edge_sum = 0;
  for (const auto& t : triangles_)
    for (int i = 0; i < 3; ++i) {
      lo = lo.cwiseMin(vertices_[t[i]]);
      hi = hi.cwiseMax(vertices_[t[i]]);
      edge_sum += (vertices_[t[(i + 1) % 3]] - vertices_[t[i]]).norm();
    }
  const double extent = std::max((hi - lo).maxCoeff(), 1e-12);
  // About two mean edges per cell: a triangle then overlaps a handful of cells and a query near
  // the surface finds its answer within the first ring.
  cell_ = std::max(2.0 * edge_sum / (3.0 * static_cast<double>(triangles_.size())), 1e-9 * extent);
  const double limit = kMaxCellsPerTriangle * static_cast<double>(triangles_.size()) + 4096.0;
  for (;;) {
    dims_ = ((hi - lo) / cell_).array().floor().cast<int>() + 1;
    const double cells = static_cast<double>(dims_.x()) * dims_.y() * dims_.z();
    if (cells <= limit) break;
    cell_ *= std::cbrt(cells / limit) * 1.01;
  }
  origin_ = lo;

  // Two passes (count, fill) into one flat array instead of a vector per cell.
  const std::size_t ncells = static_cast<std::size_t>(dims_.prod());
  cell_start_.assign(ncells + 1, 0);
  auto forEachCell = [&](const std::array<int, 3>& t, auto&& f) {
    const Vec3& a = vertices_[t[0]];
    const Vec3& b = vertices_[t[1]];
    const Vec3& c = vertices_[t[2]];
    const Eigen::Array3i c0 = cellOf(a.cwiseMin(b).cwiseMin(c));
    const Eigen::Array3i c1 = cellOf(a.cwiseMax(b).cwiseMax(c));
    for (int z = c0.z(); z <= c1.z(); ++z)
      for (int y = c0.y(); y <= c1.y(); ++y)
        for (int x = c0.x(); x <= c1.x(); ++x) f(cellIndex({x, y, z}));
  };
  for (const auto& t : triangles_)
    forEachCell(t, [&](std::size_t cell) { ++cell_start_[cell + 1]; });
  for (std::size_t i = 0; i < ncells; ++i) cell_start_[i + 1] += cell_start_[i];
  cell_triangles_.resize(cell_start_.back());
  std::vector<std::size_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t k = 0; k < triangles_.size(); ++k)
    forEachCell(triangles_[k],
                [&](std::size_t cell) { cell_triangles_[fill[cell]++] = static_cast<int>(k); });
}

Eigen::Array3i MeshDistance::cellOf(const Vec3& p) const {
  const Eigen::Array3d c = ((p - origin_) / cell_).array().floor();
  return c.max(0.0).min((dims_ - 1).cast<double>()).cast<int>();
}

double MeshDistance::operator()(const Vec3& p) const {
  int nearest = -1;
  return std::sqrt(nearestSquared(p, nearest));
}

Vec3 MeshDistance::nearestNormal(const Vec3& p) const {
  int k = -1;
  nearestSquared(p, k);
  if (k < 0) return Vec3::Zero();
  const auto& t = triangles_[k];
  return (vertices_[t[1]] - vertices_[t[0]]).cross(vertices_[t[2]] - vertices_[t[0]]).normalized();
}

double MeshDistance::nearestSquared(const Vec3& p, int& nearest) const {
  nearest = -1;
  if (triangles_.empty()) return std::numeric_limits<double>::infinity();
  ++query_;
  const Eigen::Array3i c = cellOf(p);
  double best = std::numeric_limits<double>::infinity();
  auto visit = [&](int x, int y, int z) {
    if (x < 0 || y < 0 || z < 0 || x >= dims_.x() || y >= dims_.y() || z >= dims_.z()) return;
    const std::size_t cell = cellIndex({x, y, z});
    for (std::size_t i = cell_start_[cell]; i < cell_start_[cell + 1]; ++i) {
      const int k = cell_triangles_[i];
      if (stamp_[k] == query_) continue;
      stamp_[k] = query_;
      const auto& t = triangles_[k];
      const double d =
          pointTriangleDistanceSquared(p, vertices_[t[0]], vertices_[t[1]], vertices_[t[2]]);
      if (d < best) {
        best = d;
        nearest = k;
      }
    }
  };
  const int max_ring = dims_.maxCoeff();
  for (int ring = 0; ring <= max_ring; ++ring) {
    for (int dz = -ring; dz <= ring; ++dz)
      for (int dy = -ring; dy <= ring; ++dy) {
        const bool face = std::abs(dz) == ring || std::abs(dy) == ring;
        // Off the ring's z and y faces only the two x ends belong to the ring.
        for (int dx = -ring; dx <= ring; dx += face ? 1 : std::max(1, 2 * ring))
          visit(c.x() + dx, c.y() + dy, c.z() + dz);
      }
    // Every unvisited cell differs from c by more than `ring` along some axis, along which the
    // query lies within (or beyond, on the far side) cell c: it is at least ring * cell_ away.
    const double bound = ring * cell_;
    if (best <= bound * bound) break;
  }
  return best;
}

} // namespace pcl_ipd_bench
