// Two sheets of surface closer together than the neighbourhoods (docs/algorithm.md §1): the
// faces of a thin plate, or two surfaces a few spacings apart. A kNN list that straddles both
// has no plane, and growth would stitch the sheets together; here such lists are cut down to
// the point's own sheet.
#include "engine/neighbourhood.h"

#include <pcl_ipd/engine/nearest_neighbours.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_ipd {
namespace detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Lists shorter than this are too short to tell two sheets apart.
constexpr int kMinList = 12;
// p's own sheet's plane is found among the planes through p and two of its this many nearest
// neighbours...
constexpr int kTrials = 10;
// ... as the one with the most listed points within this offset (working units: the median
// spacing is 1).
constexpr double kInlier = 0.5;
// Sorted by offset along that plane's normal, the list splits where two offsets are at least
// this far apart. Sheets 4 spacings apart with 0.1 spacings of noise still split; with 0.3 and
// more, the gap fills in (measured: a random plate then keeps about a thousand holes).
constexpr double kGap = 1.0;
// p's own sheet then holds at least this many of its points (p included).
constexpr int kMinOwn = 6;
// Both sheets are flat: the spread of the offsets of each is at most this share of their
// distance apart. The second face of a crease spreads over every offset from the crease on.
constexpr double kFlatness = 0.1;
// A side of fewer points than this is no evidence of a flat sheet unless it stands this far off.
constexpr int kFewPoints = 3;
constexpr double kFewGap = 3.0;
// Each sheet spreads in both directions, seen along the normal (the lesser variance at least
// this share of the greater): neighbouring scan lines or LiDAR rings are parallel lines, as flat
// as sheets along the normal, but one surface sampled line by line.
constexpr double kSpread = 0.1;
// The second sheet is nearer than this many times the RMS distance of p's own sheet's points:
// farther off, it is another part of the scene (a wall above a sparse ring of ground).
constexpr double kNear = 1.5;
// p's own sheet surrounds it, leaving no empty sector wider than 135 degrees (this is its
// cosine): a LiDAR ring round a pole is a flat curve, and the rings above and below it look
// like sheets, but along a curve the neighbours lie on two sides only.
constexpr double kEmptySectorCos = -0.7071067811865476;
// Points where the sheets meet (a plate's rim) inherit the gap of their split neighbours over
// this many rounds, where at least a third of their list has one.
constexpr int kInheritRounds = 2;

struct Band {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double lo = 0, hi = 0; ///< offsets along normal that bound p's own sheet
  double gap = 0;        ///< offset of the nearest point beyond them
};

struct Scratch {
  std::vector<std::pair<double, int>> offsets; ///< (offset, point), p itself as -1
  std::vector<int> ids;
  std::vector<std::pair<double, Eigen::Vector2d>> dirs;
};

bool onPlane(const PreparedCloud& c, int p, int q, const Eigen::Vector3d& n) {
  return std::abs((c.pos[q] - c.pos[p]).dot(n)) < kInlier;
}

// Of the planes through p and two of its nearest neighbours, the one nearest to the most listed
// points (p's own sheet holds most of them; a plane fit to the whole list would tilt towards the
// other). Returns that count, and the plane's unit normal in n.
int bestPlaneThrough(const PreparedCloud& c, int p, Eigen::Vector3d& n) {
  const int m = c.neighbourCount(p);
  const int* nb = c.neighbours(p);
  const int near = std::min(m, kTrials);
  int best = 0;
  for (int a = 0; a < near; ++a)
    for (int b = a + 1; b < near; ++b) {
      const Eigen::Vector3d da = c.pos[nb[a]] - c.pos[p], db = c.pos[nb[b]] - c.pos[p];
      const Eigen::Vector3d cross = da.cross(db);
      const double len = cross.norm();
      if (!(len > 0.1 * da.norm() * db.norm())) continue; // within ~6 degrees of a line
      const Eigen::Vector3d trial = cross / len;
      int count = 0;
      for (int e = 0; e < m; ++e) count += onPlane(c, p, nb[e], trial);
      if (count > best) {
        best = count;
        n = trial;
      }
    }
  return best;
}

double meanOf(const std::vector<std::pair<double, int>>& t, int from, int to) {
  double sum = 0;
  for (int e = from; e < to; ++e) sum += t[e].first;
  return sum / (to - from);
}

double spreadOf(const std::vector<std::pair<double, int>>& t, int from, int to, double mean) {
  double sum = 0;
  for (int e = from; e < to; ++e) sum += (t[e].first - mean) * (t[e].first - mean);
  return std::sqrt(sum / (to - from));
}

// Whether p's list spans two or three parallel sheets, judged along normal n: if so, the band
// of p's own sheet, and its points in s.ids.
bool splitAlong(const PreparedCloud& c, int p, const Eigen::Vector3d& n, Scratch& s, Band& band) {
  const int m = c.neighbourCount(p);
  const int* nb = c.neighbours(p);
  auto& t = s.offsets;
  t.clear();
  t.push_back({0.0, -1});
  for (int e = 0; e < m; ++e) t.push_back({(c.pos[nb[e]] - c.pos[p]).dot(n), nb[e]});
  std::sort(t.begin(), t.end());
  const int size = static_cast<int>(t.size());
  int a = 0;
  while (t[a].second != -1) ++a;
  int b = a;
  while (a > 0 && t[a].first - t[a - 1].first < kGap) --a;
  while (b + 1 < size && t[b + 1].first - t[b].first < kGap) ++b;
  if ((a == 0 && b + 1 == size) || b + 1 - a < kMinOwn) return false;

  const double own_mean = meanOf(t, a, b + 1);
  const double own_spread = spreadOf(t, a, b + 1, own_mean);
  const auto flatSide = [&](int from, int to) {
    if (from == to) return true;
    const double mean = meanOf(t, from, to);
    const double apart = std::abs(mean - own_mean);
    if (to - from < kFewPoints && apart < kFewGap) return false;
    return spreadOf(t, from, to, mean) <= kFlatness * apart && own_spread <= kFlatness * apart;
  };
  if (!flatSide(0, a) || !flatSide(b + 1, size)) return false;

  const Eigen::Vector3d u = n.unitOrthogonal(), w = n.cross(u);
  const auto seen = [&](int e) {
    const int q = t[e].second;
    const Eigen::Vector3d d =
        q < 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(c.pos[q] - c.pos[p]);
    return Eigen::Vector2d(d.dot(u), d.dot(w));
  };
  // The second sheet lies over p's own: seen along n, p's sheet reaches beyond most of its
  // points. The second face of a crease lies beyond the crease line, where p's face ends.
  const auto over = [&](int e) {
    const Eigen::Vector2d v = seen(e);
    for (int o = a; o <= b; ++o)
      if (seen(o).dot(v) >= v.squaredNorm()) return true;
    return false;
  };
  int across = 0, beyond = 0;
  for (int e = 0; e < size; ++e)
    if (e < a || e > b) {
      ++across;
      beyond += !over(e);
    }
  if (2 * beyond > across) return false;

  const auto twoDimensional = [&](int from, int to) {
    if (to - from < kFewPoints) return true;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int e = from; e < to; ++e) mean += seen(e);
    mean /= to - from;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (int e = from; e < to; ++e) cov += (seen(e) - mean) * (seen(e) - mean).transpose();
    const double half = 0.5 * cov.trace();
    const double disc = std::sqrt(std::max(0.0, half * half - cov.determinant()));
    return half - disc >= kSpread * (half + disc);
  };
  if (!twoDimensional(0, a) || !twoDimensional(a, b + 1) || !twoDimensional(b + 1, size))
    return false;

  double radius2 = 0;
  for (int e = a; e <= b; ++e) radius2 += seen(e).squaredNorm();
  const double nearest =
      std::min(a > 0 ? -t[a - 1].first : kInf, b + 1 < size ? t[b + 1].first : kInf);
  if (nearest > kNear * std::sqrt(radius2 / (b + 1 - a))) return false;

  auto& dirs = s.dirs;
  dirs.clear();
  for (int e = a; e <= b; ++e) {
    const Eigen::Vector2d v = seen(e);
    if (v.squaredNorm() > 0) dirs.push_back({0.0, v});
  }
  if (emptySectorWider(dirs, kEmptySectorCos)) return false;

  band.normal = n;
  band.lo = a > 0 ? 0.5 * (t[a - 1].first + t[a].first) : -kInf;
  band.hi = b + 1 < size ? 0.5 * (t[b].first + t[b + 1].first) : kInf;
  band.gap = nearest;
  s.ids.clear();
  for (int e = a; e <= b; ++e)
    if (t[e].second >= 0) s.ids.push_back(t[e].second);
  return true;
}

// The best plane through p, then the plane of its own sheet once split off: the split must
// hold along both.
bool ownSheet(const PreparedCloud& c, int p, Scratch& s, Band& band) {
  if (c.neighbourCount(p) < kMinList) return false;
  Eigen::Vector3d n;
  if (bestPlaneThrough(c, p, n) == 0 || !splitAlong(c, p, n, s, band)) return false;
  n = planeThrough(c, p, s.ids.data(), static_cast<int>(s.ids.size())).normal;
  return n.squaredNorm() > 0 && splitAlong(c, p, n, s, band);
}

} // namespace

std::vector<int> separateSheets(PreparedCloud& c, const std::vector<Eigen::Vector3d>& lines) {
  const int n = static_cast<int>(c.pos.size());
  c.sheet_gap.assign(n, 0.0f);
  c.sheet_planes.clear();
  // Most clouds have few split points: bands are kept for those only, gathered per thread and
  // put in point order, so the result does not depend on the thread count.
  std::vector<std::pair<int, Band>> split;
#ifdef _OPENMP
#pragma omp parallel
#endif
  {
    Scratch s;
    std::vector<std::pair<int, Band>> mine;
    Band band;
#ifdef _OPENMP
#pragma omp for schedule(static) nowait
#endif
    for (int p = 0; p < n; ++p)
      if (c.usable[p] && c.surface_normals[p].squaredNorm() == 0 && lines[p].squaredNorm() == 0 &&
          ownSheet(c, p, s, band))
        mine.push_back({p, band});
#ifdef _OPENMP
#pragma omp critical
#endif
    split.insert(split.end(), mine.begin(), mine.end());
  }
  std::sort(split.begin(), split.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<int> rebuilt;
  rebuilt.reserve(split.size());
  for (const auto& f : split) rebuilt.push_back(f.first);
  if (rebuilt.empty()) return rebuilt;

  // The lists are rebuilt from a wider search, keeping the points of p's own sheet: twice k,
  // since up to half of the nearest lie on the other sheet.
  const int k = c.k;
  nearestNeighboursAmong(c.pos, c.usable, rebuilt, 2 * k, [&](int q, const int* w, int found) {
    const int p = rebuilt[q];
    const Band& band = split[q].second;
    c.sheet_gap[p] = static_cast<float>(band.gap);
    int* dst = c.knn.data() + static_cast<std::size_t>(p) * k;
    int m = 0;
    for (int e = 0; e < found && m < k; ++e) {
      const double t = (c.pos[w[e]] - c.pos[p]).dot(band.normal);
      if (t > band.lo && t < band.hi) dst[m++] = w[e];
    }
    std::fill(dst + m, dst + k, -1);
    c.knn_count[p] = m;
  });

  // Points where the sheets meet keep lists that span both, but they too have a second sheet
  // close by: they take the median gap of their neighbours that have one. In rounds, each on
  // the gaps of the last, so the result does not depend on the order.
  std::vector<char> inherited(n, 0);
  std::vector<float> gaps;
  for (int round = 0; round < kInheritRounds; ++round) {
    std::vector<float> next = c.sheet_gap;
    for (int p = 0; p < n; ++p) {
      if (!c.usable[p] || c.sheet_gap[p] > 0) continue;
      gaps.clear();
      const int* nb = c.neighbours(p);
      for (int e = 0; e < c.neighbourCount(p); ++e)
        if (c.sheet_gap[nb[e]] > 0) gaps.push_back(c.sheet_gap[nb[e]]);
      if (gaps.empty() || 3 * static_cast<int>(gaps.size()) < c.neighbourCount(p)) continue;
      const auto mid = gaps.begin() + gaps.size() / 2;
      std::nth_element(gaps.begin(), mid, gaps.end());
      next[p] = *mid;
      inherited[p] = 1;
    }
    c.sheet_gap.swap(next);
  }

  // Where most of their list lies on their own sheet, that sheet's plane tells which edges would
  // cut through the plate from face to face (PreparedCloud::acrossSheets). It is kept apart
  // from their surface normal: the rules that keep triangles along the surface need a plane
  // that fits the whole neighbourhood, and at a rim none does. Split points keep their band's
  // plane too, for when the refit of their cut list is not planar.
  std::vector<Eigen::Vector3d> planes(n, Eigen::Vector3d::Zero());
  for (const auto& f : split) planes[f.first] = f.second.normal;
#ifdef _OPENMP
#pragma omp parallel
#endif
  {
    std::vector<int> ids;
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
    for (int p = 0; p < n; ++p) {
      if (!inherited[p] || c.surface_normals[p].squaredNorm() > 0) continue;
      const int m = c.neighbourCount(p);
      const int* nb = c.neighbours(p);
      Eigen::Vector3d plane;
      if (2 * bestPlaneThrough(c, p, plane) < m) continue;
      ids.clear();
      for (int e = 0; e < m; ++e)
        if (onPlane(c, p, nb[e], plane)) ids.push_back(nb[e]);
      const PlaneFit fit = planeThrough(c, p, ids.data(), static_cast<int>(ids.size()));
      if (fit.planar()) planes[p] = fit.normal;
    }
  }
  for (int p = 0; p < n; ++p)
    if (planes[p].squaredNorm() > 0) c.sheet_planes.push_back({p, planes[p].cast<float>()});
  return rebuilt;
}

} // namespace detail
} // namespace pcl_ipd
