// The camera model of an organized cloud (docs/algorithm.md §10). An RGB-D or stereo frame is a
// pinhole image: every point of a column has the same x/z, every point of a row the same y/z. A
// LiDAR range image is spherical: a column is an azimuth, a row an elevation. The model is read
// off the points (a median per column and per row), so no intrinsics are needed. A point whose
// position disagrees with its pixel by more than a fraction of a pixel is left off the grid:
// with every point that close, triangles of the grid cannot overlap as seen from the sensor,
// and so cannot intersect in space.
#include "engine/grid_chart.h"

#include <pcl_ipd/engine/types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace pcl_ipd {
namespace detail {
namespace {

enum class Model { Pinhole, Spherical };

// Beyond this elevation the azimuth chart is too distorted near the pole for straight chart
// edges to stand for the triangles' edges.
constexpr double kMaxElevation = 80.0 * kPi / 180.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// `side`: +1 for a pinhole looking along +z, -1 along -z (PCD files often state the sensor
// turned half a turn about x, as PCL's own test frames do). A column's coordinate, then a row's;
// false where the point has none (behind a pinhole, on a sphere's axis or near its poles).
bool columnValue(Model m, int side, const Eigen::Vector3d& q, double& a) {
  if (m == Model::Pinhole) {
    if (!(q.z() * side > 0)) return false;
    a = q.x() / q.z();
  } else {
    if (q.x() == 0 && q.y() == 0) return false;
    a = std::atan2(q.y(), q.x());
  }
  return std::isfinite(a);
}

bool rowValue(Model m, int side, const Eigen::Vector3d& q, double& b) {
  if (m == Model::Pinhole) {
    if (!(q.z() * side > 0)) return false;
    b = q.y() / q.z();
  } else {
    const double r = std::hypot(q.x(), q.y());
    if (!(r > 0)) return false;
    b = std::atan2(q.z(), r);
    if (std::abs(b) > kMaxElevation) return false;
  }
  return std::isfinite(b);
}

bool project(Model m, int side, const Eigen::Vector3d& q, double& a, double& b) {
  return columnValue(m, side, q, a) && rowValue(m, side, q, b);
}

// x into (-pi, pi] for angles; the differences wrapped here are within two turns.
double wrapped(double x, bool periodic) {
  if (!periodic) return x;
  if (x > kPi) return x - 2 * kPi;
  if (x <= -kPi) return x + 2 * kPi;
  return x;
}

// Points sampled along a line for its median: enough for a robust one, few enough that the
// model costs little beside the one pass that checks every point.
constexpr int kLineSamples = 31;

// The median coordinate of each of `lines` lines (columns or rows) of `along` pixels, from
// `value(pixel, out)` (false where a pixel has none), sampling about kLineSamples of each;
// interpolated over lines without points, and unwrapped when the coordinate is an angle. False
// when fewer than two lines have points.
template <class Pixel, class Value>
bool lineTable(int lines, int along, Pixel pixel, Value value, bool periodic,
               std::vector<double>& table) {
  table.assign(lines, kNaN);
  const int step = std::max(1, along / kLineSamples);
  for (int l = 0; l < lines; ++l) {
    std::vector<double> v;
    v.reserve(along / step + 1);
    // A sparse line (an image mostly without returns) is read whole.
    for (int pass = 0; pass < 2 && v.size() < 8; ++pass) {
      v.clear();
      for (int i = pass == 0 ? step / 2 : 0; i < along; i += pass == 0 ? step : 1) {
        double x;
        if (!value(pixel(l, i), x)) continue;
        v.push_back(v.empty() ? x : v[0] + wrapped(x - v[0], periodic));
      }
      if (step == 1) break;
    }
    if (v.empty()) continue;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    table[l] = *mid;
  }
  std::vector<int> known;
  for (int l = 0; l < lines; ++l) {
    if (std::isnan(table[l])) continue;
    if (!known.empty())
      table[l] = table[known.back()] + wrapped(table[l] - table[known.back()], periodic);
    known.push_back(l);
  }
  if (known.size() < 2) return false;
  const auto at = [&](int i0, int i1, int l) {
    return table[i0] + (table[i1] - table[i0]) * (l - i0) / static_cast<double>(i1 - i0);
  };
  for (std::size_t k = 0; k + 1 < known.size(); ++k)
    for (int l = known[k] + 1; l < known[k + 1]; ++l) table[l] = at(known[k], known[k + 1], l);
  for (int l = 0; l < known.front(); ++l) table[l] = at(known[0], known[1], l);
  const int last = known.back(), before = known[known.size() - 2];
  for (int l = last + 1; l < lines; ++l) table[l] = at(before, last, l);
  return true;
}

// The steps between consecutive lines: all of one sign, none zero. Returns their median size
// and, relative to it, the smallest and largest; false when the table is not monotonic.
bool stepRange(const std::vector<double>& t, double& median, double& lo, double& hi, int& sign) {
  std::vector<double> d(t.size() - 1);
  sign = t[1] > t[0] ? 1 : -1;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    d[i] = (t[i + 1] - t[i]) * sign;
    if (!(d[i] > 0) || !std::isfinite(d[i])) return false;
  }
  const auto [mn, mx] = std::minmax_element(d.begin(), d.end());
  const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  median = *mid;
  lo = *mn / median;
  hi = *mx / median;
  return true;
}

struct Fit {
  GridChart chart;
  std::string why;
};

// One model's grid. The tolerance follows from the grid's shape (docs/algorithm.md §10): with
// every vertex within delta (Euclidean, in median steps) of its lattice position, two triangles
// without a common vertex stay apart while 2 delta is below the smallest vertex-to-diagonal
// distance, and two sharing only a vertex keep their angular gap while each edge turns by less
// than half the smallest lattice angle. Triangles sharing an edge are kept apart by the
// orientation test of every triangle.
bool fitModel(Model m, const std::vector<Eigen::Vector3d>& q, int w, int h, double max_off,
              Fit& fit) {
  const int n = w * h;
  const bool periodic = m == Model::Spherical;
  GridChart& c = fit.chart;
  c.projection = periodic ? "spherical" : "pinhole";
  long long usable = 0, ahead = 0;
  for (int p = 0; p < n; ++p) {
    if (!q[p].allFinite()) continue;
    ++usable;
    ahead += q[p].z() > 0;
  }
  const int side = 2 * ahead >= usable ? 1 : -1;
  // Points behind a pinhole are off its grid: with too many, it is not one (a LiDAR sweep).
  const long long behind = side > 0 ? usable - ahead : ahead;
  if (!periodic && static_cast<double>(behind) > max_off * static_cast<double>(usable)) {
    fit.why = "too many of its points lie behind the camera";
    return false;
  }
  c.usable = static_cast<std::size_t>(usable);
  // Chart coordinates are computed where they are needed rather than stored: two passes over
  // a frame's memory cost more than the divisions.
  const auto column_value = [&](int p, double& x) {
    return q[p].allFinite() && columnValue(m, side, q[p], x);
  };
  const auto row_value = [&](int p, double& y) {
    return q[p].allFinite() && rowValue(m, side, q[p], y);
  };
  std::vector<double> cols, rows;
  double sa, sb, wlo, whi, hlo, hhi;
  int sign_a, sign_b;
  if (!lineTable(
          w, h, [w](int l, int i) { return i * w + l; }, column_value, periodic, cols) ||
      !lineTable(
          h, w, [w](int l, int i) { return l * w + i; }, row_value, false, rows) ||
      !stepRange(cols, sa, wlo, whi, sign_a) || !stepRange(rows, sb, hlo, hhi, sign_b)) {
    fit.why = "its columns and rows do not follow the model";
    return false;
  }
  const double d_min = wlo * hlo / std::hypot(wlo, hlo);
  const double gap = std::atan(std::min(hlo / whi, wlo / hhi));
  const double shortest = std::min(wlo, hlo);
  double tol = 0.8 * std::min(d_min, shortest * std::sin(gap / 2)) / (2 * std::sqrt(2.0));
  if (periodic) {
    // Seen from the sensor a triangle's edges are great-circle arcs, which bow away from the
    // straight chart edges by up to about sin(2 elevation) az_step^2 / (16 el_step) rows: the
    // bow (twice that, to be safe) comes off the tolerance, and a grid too coarse for it is
    // no chart.
    double bow = 0;
    for (const double el : rows)
      bow = std::max(bow, std::abs(std::sin(2 * el)) * sa * sa / (8 * sb));
    if (bow > tol / 2) {
      fit.why = "its columns are too far apart for the rays' arcs to be taken for straight";
      return false;
    }
    tol -= bow;
  }
  // A sweep of more than a turn would put its last columns over its first.
  const double turn = 2 * kPi - 0.5 * sa;
  c.on_grid.assign(n, 0);
  // Within tolerance of the pixel's ray. For a spherical image the angle to the column's
  // half-plane and to the row's cone is compared through its sine, from per-line sines and
  // cosines: no arc tangents in the one pass over every point.
  std::vector<double> cos_col, sin_col, cos_row, sin_row;
  if (periodic) {
    for (const double a : cols) {
      cos_col.push_back(std::cos(a));
      sin_col.push_back(std::sin(a));
    }
    for (const double b : rows) {
      cos_row.push_back(std::cos(b));
      sin_row.push_back(std::sin(b));
    }
  }
  const double sin_tol_a = std::sin(tol * sa), sin_tol_b = std::sin(tol * sb);
  const double sin_max_elevation = std::sin(kMaxElevation);
  const auto within = [&](const Eigen::Vector3d& x, int u, int v) {
    if (!periodic) {
      double a, b;
      return project(m, side, x, a, b) && std::abs(a - cols[u]) <= tol * sa &&
             std::abs(b - rows[v]) <= tol * sb;
    }
    const double rxy = std::hypot(x.x(), x.y()), r = std::hypot(rxy, x.z());
    if (!(rxy > 0) || std::abs(x.z()) > sin_max_elevation * r) return false;
    const double sin_a = (x.y() * cos_col[u] - x.x() * sin_col[u]) / rxy;
    const double cos_a = (x.x() * cos_col[u] + x.y() * sin_col[u]) / rxy;
    const double sin_b = (x.z() * cos_row[v] - rxy * sin_row[v]) / r;
    const double cos_b = (rxy * cos_row[v] + x.z() * sin_row[v]) / r;
    return cos_a > 0 && std::abs(sin_a) <= sin_tol_a && cos_b > 0 && std::abs(sin_b) <= sin_tol_b;
  };
  long long off = 0;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) reduction(+ : off)
#endif
  for (int p = 0; p < n; ++p) {
    if (!q[p].allFinite()) continue;
    const int u = p % w, v = p / w;
    if ((periodic && std::abs(cols[u] - cols[0]) > turn) || !within(q[p], u, v)) {
      ++off;
      continue;
    }
    c.on_grid[p] = 1;
  }
  c.off_grid = static_cast<std::size_t>(off);
  // The chart's orientation is det(p, q, r)'s, divided by z^3 for a pinhole.
  c.spherical = periodic;
  c.side = side;
  c.columns = std::move(cols);
  c.column_step = sa;
  c.row_step = sb;
  c.chart_sign = sign_a * sign_b;
  c.lattice_sign = c.chart_sign * (periodic ? 1 : side);
  if (usable > 0 && static_cast<double>(off) > max_off * static_cast<double>(usable)) {
    std::ostringstream why;
    why.precision(3);
    why << 100.0 * static_cast<double>(off) / static_cast<double>(usable)
        << " % of its points lie off the grid of a " << c.projection
        << " image seen from the sensor pose";
    fit.why = why.str();
    return false;
  }
  return true;
}

} // namespace

Eigen::Vector2d GridChart::at(const Eigen::Vector3d& q, int u) const {
  double a = 0, b = 0;
  project(spherical ? Model::Spherical : Model::Pinhole, side, q, a, b);
  return Eigen::Vector2d((columns[u] + wrapped(a - columns[u], spherical)) / column_step,
                         b / row_step);
}

bool fitChart(const std::vector<Eigen::Vector3d>& q, int width, int height, double max_off_fraction,
              GridChart& chart, std::string& why) {
  if (width < 2 || height < 2) {
    why = "an image needs at least 2 x 2 pixels";
    return false;
  }
  Fit pinhole;
  if (fitModel(Model::Pinhole, q, width, height, max_off_fraction, pinhole)) {
    chart = std::move(pinhole.chart);
    return true;
  }
  Fit spherical;
  if (fitModel(Model::Spherical, q, width, height, max_off_fraction, spherical)) {
    chart = std::move(spherical.chart);
    return true;
  }
  why = "the cloud is not an image seen from its sensor pose: as a pinhole image, " + pinhole.why +
        "; as a spherical range image, " + spherical.why;
  return false;
}

} // namespace detail
} // namespace pcl_ipd
