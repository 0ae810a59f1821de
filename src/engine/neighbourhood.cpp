#include "engine/neighbourhood.h"

#include <pcl_ipd/engine/nearest_neighbours.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace pcl_ipd {
namespace detail {
namespace {

// Closer than this (relative to the median distance of a point's kNN list) two points are one
// sample: a triangle on both would be degenerate, and a list full of copies would hide the real
// neighbours.
constexpr double kDuplicateRelativeDistance = 1e-6;

// A point whose neighbours leave an empty sector wider than 90 degrees around it, seen along its
// plane normal, sits at the rim of a gap in the sampling (a void in a random sample, the end of
// a scan line): its kNN list all lies on one side (see onRim). Such a point's reach grows by this
// factor, so that edges can cross the gap to the far rim.
constexpr double kRimReach = 2.0;

// Points closer than this many rounding errors of their coordinates count as coincident.
constexpr double kRoundingSpacings = 256;

// Linear lists are rebuilt from this many times k nearest points...
constexpr int kWideSearch = 4;
// ... taking, after the nearest half, points more than 60 degrees off the line.
constexpr double kOffLine = 0.5;

struct Entry {
  double d2;
  int index;
  bool operator<(const Entry& o) const { return d2 < o.d2 || (d2 == o.d2 && index < o.index); }
};

// Calls f(squared distance, index) for every usable point in p's given list (unsorted, possibly
// repeated).
template <class F>
void forEachListed(const EngineInput& in, const std::vector<char>& usable, int p, F&& f) {
  const auto& pts = in.points;
  const int n = static_cast<int>(pts.size());
  const int* list = in.neighbours.data() + static_cast<std::size_t>(p) * in.stride;
  for (int e = 0; e < in.stride; ++e) {
    const int q = list[e];
    if (q < 0 || q >= n || q == p || !usable[q]) continue;
    f((pts[q] - pts[p]).squaredNorm(), q);
  }
}

// Sorted, de-duplicated neighbour entries of p among the usable points; ties broken by index so
// that the result never depends on the search structure's order.
void collect(const EngineInput& in, const std::vector<char>& usable, int p,
             std::vector<Entry>& out) {
  out.clear();
  forEachListed(in, usable, p, [&](double d2, int q) { out.push_back({d2, q}); });
  // The engine's own kNN delivers sorted lists already.
  if (!std::is_sorted(out.begin(), out.end())) std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end(),
                        [](const Entry& a, const Entry& b) { return a.index == b.index; }),
            out.end());
}

double medianNearestDistance(const EngineInput& in, const std::vector<char>& usable) {
  const int n = static_cast<int>(in.points.size());
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
#ifdef _OPENMP
#pragma omp parallel for schedule(static)
#endif
  for (int p = 0; p < n; ++p) {
    if (!usable[p]) continue;
    forEachListed(in, usable, p, [&](double d2, int) {
      if (d2 > 0 && d2 < nearest[p]) nearest[p] = d2;
    });
  }
  std::vector<double> d;
  d.reserve(n);
  for (const double d2 : nearest)
    if (d2 < std::numeric_limits<double>::infinity()) d.push_back(std::sqrt(d2));
  if (d.empty()) return 0;
  auto mid = d.begin() + d.size() / 2;
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

// Per-axis median of the usable points: the working origin. Unlike the bounding box's centre it
// stays among the points when a few lie 1e15 away, so their coordinates keep all their digits.
Eigen::Vector3d medianPoint(const std::vector<Eigen::Vector3d>& pts,
                            const std::vector<char>& usable) {
  std::vector<double> v;
  v.reserve(pts.size());
  Eigen::Vector3d m;
  for (int d = 0; d < 3; ++d) {
    v.clear();
    for (std::size_t p = 0; p < pts.size(); ++p)
      if (usable[p]) v.push_back(pts[p][d]);
    auto mid = v.begin() + v.size() / 2;
    std::nth_element(v.begin(), mid, v.end());
    m[d] = *mid;
  }
  return m;
}

double medianDistance(const std::vector<Eigen::Vector3d>& pts, const std::vector<char>& usable,
                      const Eigen::Vector3d& centre) {
  std::vector<double> v;
  v.reserve(pts.size());
  for (std::size_t p = 0; p < pts.size(); ++p)
    if (usable[p]) v.push_back((pts[p] - centre).cwiseAbs().maxCoeff());
  auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The plane and line fits of p's kNN list, from one eigen decomposition of its covariance.
struct Fit {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero(); ///< zero unless planar (kPlanarVariation)
  Eigen::Vector3d line = Eigen::Vector3d::Zero();   ///< zero unless linear (kLinearShare)
};

Fit fitNeighbourhood(const PreparedCloud& c, int p) {
  Fit fit;
  const PlaneFit plane = listPlane(c, p);
  if (plane.planar()) fit.normal = plane.normal;
  fit.line = plane.line;
  return fit;
}

// Monotone in the angle of (x, y) over [0, 4), without a trigonometric call.
double pseudoAngle(double x, double y) {
  const double r = std::abs(x) + std::abs(y);
  if (y >= 0) return x >= 0 ? y / r : 1 - x / r;
  return x < 0 ? 2 - y / r : 3 + x / r;
}

// Whether the neighbours of p leave an empty sector wider than 90 degrees around it, seen along
// the plane normal n. `dirs` is scratch space.
bool onRim(const PreparedCloud& c, int p, const Eigen::Vector3d& n,
           std::vector<std::pair<double, Eigen::Vector2d>>& dirs) {
  const Eigen::Vector3d u = n.unitOrthogonal(), w = n.cross(u);
  const int* nb = c.neighbours(p);
  dirs.clear();
  for (int e = 0; e < c.neighbourCount(p); ++e) {
    const Eigen::Vector3d d = c.pos[nb[e]] - c.pos[p];
    const Eigen::Vector2d q(d.dot(u), d.dot(w));
    if (q.squaredNorm() > 0) dirs.push_back({0.0, q});
  }
  return emptySectorWider(dirs, 0.0);
}

// A kNN list along a line (the points of one scan line or LiDAR ring are far closer to each
// other than to the next line) holds no neighbour across, so the growth could never join
// the lines. Such lists are rebuilt from a wider search: the nearest half as before, then the
// nearest points off the line's direction.
// `lines` holds each point's line direction, zero where its list is not linear. Returns the
// points whose lists were rebuilt.
std::vector<int> balanceLinearLists(PreparedCloud& c, const std::vector<Eigen::Vector3d>& lines) {
  const int n = static_cast<int>(c.pos.size());
  std::vector<int> linear;
  for (int p = 0; p < n; ++p)
    if (c.usable[p] && lines[p].squaredNorm() > 0) linear.push_back(p);
  if (linear.empty()) return linear;
  const int k = c.k;
  nearestNeighboursAmong(c.pos, c.usable, linear, kWideSearch * k,
                         [&](int q, const int* w, int found) {
                           // Per thread: the sink runs on the search's threads.
                           thread_local std::vector<Entry> kept;
                           thread_local std::vector<char> taken;
                           const int p = linear[q];
                           kept.clear();
                           taken.assign(found, 0);
                           const auto take = [&](int e) {
                             taken[e] = 1;
                             kept.push_back({(c.pos[w[e]] - c.pos[p]).squaredNorm(), w[e]});
                           };
                           for (int e = 0; e < found && static_cast<int>(kept.size()) < k / 2; ++e)
                             take(e);
                           for (int e = 0; e < found && static_cast<int>(kept.size()) < k; ++e) {
                             const Eigen::Vector3d d = c.pos[w[e]] - c.pos[p];
                             if (!taken[e] && std::abs(d.dot(lines[p])) < kOffLine * d.norm())
                               take(e);
                           }
                           for (int e = 0; e < found && static_cast<int>(kept.size()) < k; ++e)
                             if (!taken[e]) take(e);
                           std::sort(kept.begin(), kept.end());
                           int* dst = c.knn.data() + static_cast<std::size_t>(p) * k;
                           for (std::size_t e = 0; e < kept.size(); ++e) dst[e] = kept[e].index;
                           c.knn_count[p] = static_cast<int>(kept.size());
                         });
  return linear;
}

} // namespace

// Sorted by pseudo-angle, the directions are in angular order; the step from x to the next, y,
// is wider than the limit when y lies clockwise of x or beyond the limit's cosine from it.
bool emptySectorWider(std::vector<std::pair<double, Eigen::Vector2d>>& dirs, double cos_limit) {
  if (dirs.size() < 2) return true;
  for (auto& d : dirs) d.first = pseudoAngle(d.second.x(), d.second.y());
  std::sort(dirs.begin(), dirs.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  for (std::size_t a = 0; a < dirs.size(); ++a) {
    const Eigen::Vector2d& x = dirs[a].second;
    const Eigen::Vector2d& y = dirs[(a + 1) % dirs.size()].second;
    if (x.x() * y.y() - x.y() * y.x() < 0 || x.dot(y) < cos_limit * x.norm() * y.norm())
      return true;
  }
  return false;
}

PlaneFit planeThrough(const PreparedCloud& c, int p, const int* ids, int count) {
  PlaneFit plane;
  Eigen::Vector3d mean = c.pos[p];
  for (int e = 0; e < count; ++e) mean += c.pos[ids[e]];
  mean /= count + 1;
  Eigen::Matrix3d cov = (c.pos[p] - mean) * (c.pos[p] - mean).transpose();
  for (int e = 0; e < count; ++e)
    cov += (c.pos[ids[e]] - mean) * (c.pos[ids[e]] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  const Eigen::Vector3d lambda = eig.eigenvalues();
  const double sum = lambda.sum();
  if (!(sum > 0)) return plane;
  plane.normal = eig.eigenvectors().col(0).normalized();
  plane.variation = lambda(0) / sum;
  if (lambda(1) < kLinearShare * lambda(2)) plane.line = eig.eigenvectors().col(2).normalized();
  return plane;
}

PlaneFit listPlane(const PreparedCloud& c, int p) {
  const int m = c.neighbourCount(p);
  if (m < 5) return PlaneFit();
  return planeThrough(c, p, c.neighbours(p), m);
}

void dropPoints(PreparedCloud& c, const std::vector<int>& points) {
  for (const int p : points)
    if (c.usable[p]) {
      c.usable[p] = 0;
      --c.usable_count;
    }
  for (int p = 0; p < static_cast<int>(c.pos.size()); ++p) {
    int* list = c.knn.data() + static_cast<std::size_t>(p) * c.k;
    int kept = 0;
    for (int e = 0; e < c.knn_count[p]; ++e)
      if (c.usable[list[e]]) list[kept++] = list[e];
    std::fill(list + kept, list + c.knn_count[p], -1);
    c.knn_count[p] = kept;
  }
}

bool PreparedCloud::sensorCosine(int a, int b, int c, double& cosine) const {
  const Eigen::Vector3d at = (pos[a] + pos[b] + pos[c]) / 3.0;
  Eigen::Vector3d toward = Eigen::Vector3d::Zero();
  for (const int v : {a, b, c}) {
    const bool own = !viewpoints.empty() && viewpoints[v].allFinite();
    if (!own && !has_viewpoint) continue;
    const Eigen::Vector3d ray = (own ? viewpoints[v] : viewpoint) - at;
    const double len = ray.norm();
    if (len > 0) toward += ray / len;
  }
  const double len = toward.norm();
  if (!(len > 1e-9)) return false;
  const Eigen::Vector3d n = (pos[b] - pos[a]).cross(pos[c] - pos[a]);
  const double area2 = n.norm();
  cosine = area2 > 0 ? n.dot(toward) / (area2 * len) : 0.0;
  return true;
}

double PreparedCloud::sensorVote(int a, int b, int c) const {
  double cosine = 0;
  if (!sensorCosine(a, b, c, cosine) || std::abs(cosine) <= kBackFace) return 0;
  return 0.5 * (pos[b] - pos[a]).cross(pos[c] - pos[a]).norm() * cosine;
}

bool prepareCloud(const EngineInput& in, int k, PreparedCloud& out, std::string& message,
                  const ProgressCallback& progress, bool* cancelled) {
  const auto& pts = in.points;
  const int n = static_cast<int>(pts.size());
  if (cancelled) *cancelled = false;
  const auto stop = [&](std::size_t pass) {
    if (!progress) return false;
    Progress pr;
    pr.stage = "preparation";
    pr.done = pass;
    pr.total = 5;
    if (progress(pr)) return false;
    if (cancelled) *cancelled = true;
    message = "cancelled by the progress callback; the mesh is empty";
    return true;
  };
  out = PreparedCloud();
  out.usable.assign(n, 0);
  for (int p = 0; p < n; ++p) out.usable[p] = usablePosition(pts[p]);

  // Copies are judged against each point's own neighbourhood, not the cloud's spacing: where
  // every point comes with near copies, the spacing measured would be that of the copies. The
  // scale is the median distance of its list, which neither copies (unless they fill half of
  // it) nor a far outlier in it can shift. Lower index wins, so the surviving copy is
  // deterministic; decided on the usable points before any is dropped, so that points can be
  // judged in parallel.
  // Points of a given mesh (EngineInput::mesh) are kept, and win over the others.
  std::vector<char> copy(n, 0), pinned(n, 0);
  for (const auto& t : in.mesh)
    for (const int v : t)
      if (v >= 0 && v < n) pinned[v] = 1;
#ifdef _OPENMP
#pragma omp parallel
#endif
  {
    std::vector<double> d2s;
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
    for (int p = 0; p < n; ++p) {
      if (!out.usable[p] || pinned[p]) continue;
      d2s.clear();
      forEachListed(in, out.usable, p, [&](double d2, int) { d2s.push_back(d2); });
      if (d2s.empty()) continue;
      auto mid = d2s.begin() + d2s.size() / 2;
      std::nth_element(d2s.begin(), mid, d2s.end());
      const double dup2 = kDuplicateRelativeDistance * kDuplicateRelativeDistance * *mid;
      bool c = false;
      forEachListed(in, out.usable, p,
                    [&](double d2, int q) { c = c || (d2 <= dup2 && (q < p || pinned[q])); });
      copy[p] = c;
    }
  }
  for (int p = 0; p < n; ++p)
    if (copy[p]) {
      out.usable[p] = 0;
      ++out.duplicates;
    }

  if (stop(0)) return false;
  out.spacing = medianNearestDistance(in, out.usable);
  if (!(out.spacing > 0)) {
    message = "fewer than three distinct finite points";
    return false;
  }
  for (int p = 0; p < n; ++p) out.usable_count += out.usable[p];
  if (out.usable_count < 3) {
    message = "fewer than three distinct finite points";
    return false;
  }
  out.centre = medianPoint(pts, out.usable);
  // Coordinates carry a rounding error of about eps times their magnitude: points closer than a
  // few hundred such errors are the same point written differently, and their "geometry" is
  // noise. Magnitude is that of the centre plus the typical offset from it, so that one far
  // outlier does not condemn the rest.
  const double magnitude =
      out.centre.cwiseAbs().maxCoeff() + medianDistance(pts, out.usable, out.centre);
  if (out.spacing <= kRoundingSpacings * std::numeric_limits<double>::epsilon() * magnitude) {
    std::ostringstream why;
    why << "the points coincide to within the rounding of their coordinates (spacing "
        << out.spacing << " at magnitude " << magnitude << ")";
    message = why.str();
    return false;
  }
  const double scale = 1.0 / out.spacing;
  out.pos.assign(n, Eigen::Vector3d::Zero());
  for (int p = 0; p < n; ++p)
    if (out.usable[p]) out.pos[p] = (pts[p] - out.centre) * scale;

  if (static_cast<int>(in.normals.size()) == n) {
    out.normals.assign(n, Eigen::Vector3d::Zero());
    for (int p = 0; p < n; ++p) {
      const Eigen::Vector3d& v = in.normals[p];
      const double len = v.norm();
      if (v.allFinite() && len > 1e-12) out.normals[p] = v / len;
    }
  }

  out.k = k;
  out.knn.assign(static_cast<std::size_t>(n) * k, -1);
  out.knn_count.assign(n, 0);
  // Per-point work with per-point outputs: the result does not depend on the thread count.
#ifdef _OPENMP
#pragma omp parallel
#endif
  {
    std::vector<Entry> entries;
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
    for (int p = 0; p < n; ++p) {
      if (!out.usable[p]) continue;
      collect(in, out.usable, p, entries);
      const int m = std::min<int>(k, static_cast<int>(entries.size()));
      int* dst = out.knn.data() + static_cast<std::size_t>(p) * k;
      for (int e = 0; e < m; ++e) dst[e] = entries[e].index;
      out.knn_count[p] = m;
    }
  }
  if (stop(1)) return false;
  // Lists that lost entries to near duplicates are searched again among the distinct points,
  // so that copies never crowd out real neighbours.
  std::vector<int> crowded;
  for (int p = 0; p < n; ++p) {
    if (!out.usable[p] || out.knn_count[p] >= k) continue;
    bool lost = false;
    forEachListed(in, copy, p, [&](double, int) { lost = true; });
    if (lost) crowded.push_back(p);
  }
  if (!crowded.empty()) {
    std::vector<int> lists;
    nearestNeighboursAmong(out.pos, out.usable, crowded, k, lists);
    for (std::size_t q = 0; q < crowded.size(); ++q) {
      const int* src = lists.data() + q * k;
      int* dst = out.knn.data() + static_cast<std::size_t>(crowded[q]) * k;
      int m = 0;
      for (; m < k && src[m] >= 0; ++m) dst[m] = src[m];
      out.knn_count[crowded[q]] = m;
    }
  }
  // One fit per point gives its plane, and tells the lists that lie along a line; those are
  // rebuilt, and fitted again.
  out.surface_normals.assign(n, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> lines(n, Eigen::Vector3d::Zero());
#ifdef _OPENMP
#pragma omp parallel for schedule(static)
#endif
  for (int p = 0; p < n; ++p)
    if (out.usable[p]) {
      const Fit fit = fitNeighbourhood(out, p);
      out.surface_normals[p] = fit.normal;
      lines[p] = fit.line;
    }
  if (stop(2)) return false;
  const auto refit = [&out](const std::vector<int>& points) {
    const int count = static_cast<int>(points.size());
#ifdef _OPENMP
#pragma omp parallel for schedule(static)
#endif
    for (int q = 0; q < count; ++q)
      out.surface_normals[points[q]] = fitNeighbourhood(out, points[q]).normal;
  };
  // Lists that span two close sheets are cut down to the point's own (sheets.cpp).
  refit(separateSheets(out, lines));
  if (stop(3)) return false;
  refit(balanceLinearLists(out, lines));
  out.reach2.assign(n, 0.0);
  for (int p = 0; p < n; ++p)
    if (out.knn_count[p] > 0)
      out.reach2[p] = (out.pos[out.neighbours(p)[out.knn_count[p] - 1]] - out.pos[p]).squaredNorm();
  std::vector<double> reach;
  for (int p = 0; p < n; ++p)
    if (out.knn_count[p] > 0) reach.push_back(out.reach2[p]);
  if (!reach.empty()) {
    auto mid = reach.begin() + reach.size() / 2;
    std::nth_element(reach.begin(), mid, reach.end());
    out.median_reach = std::sqrt(*mid);
  }

  if (stop(4)) return false;
  // Rims of gaps reach twice as far (see kRimReach). Decided on the kNN reach of every point
  // before any grows, so the result does not depend on the order or the thread count.
  std::vector<char> rim(n, 0);
#ifdef _OPENMP
#pragma omp parallel
#endif
  {
    std::vector<std::pair<double, Eigen::Vector2d>> dirs;
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
    for (int p = 0; p < n; ++p)
      if (out.surface_normals[p].squaredNorm() > 0 && out.knn_count[p] >= 5)
        rim[p] = onRim(out, p, out.surface_normals[p], dirs);
  }
  for (int p = 0; p < n; ++p)
    if (rim[p]) out.reach2[p] *= kRimReach * kRimReach;
  return true;
}

} // namespace detail
} // namespace pcl_ipd
