#include "support/shapes.h"

#include "support/rng.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <utility>

namespace pcl_ipd_test {
namespace {

using Vec3 = Eigen::Vector3d;
using Field = std::function<double(const Vec3&)>;
constexpr double kPi = 3.14159265358979323846;

// Candidates per requested point: enough that greedy thinning saturates everywhere, which is what
// makes the result near-uniform even though the candidates themselves are only roughly uniform.
constexpr std::size_t kCandidatesPerPoint = 12;
// Points per r^2 of area left by saturated greedy Poisson-disk thinning with radius r (random
// sequential adsorption); only the first radius guess depends on it.
constexpr double kThinningDensity = 0.6;
// Scan lines: the gap between lines over the spacing of the points along one.
constexpr double kScanAnisotropy = 3.0;

// Sparse uniform grid: open-addressing hash of cells, each holding a linked list of point indices.
// Keys use 21 bits per axis; the wrap-around beyond that only merges far-away cells, which costs
// time but never correctness (callers check distances).
class Grid {
public:
  explicit Grid(double cell) : inv_(1.0 / cell) { rehash(1024); }

  void insert(const Vec3& p, std::size_t idx) {
    if (2 * (used_ + 1) > keys_.size()) rehash(2 * keys_.size());
    const std::uint64_t k = key(coord(p));
    const std::size_t s = slot(k);
    if (heads_[s] == kNone) keys_[s] = k, ++used_;
    if (next_.size() <= idx) next_.resize(idx + 1, kNone);
    next_[idx] = heads_[s];
    heads_[s] = idx;
  }
  // Calls f(index) for the points in the cells at Chebyshev distance exactly `ring` from p's cell
  // until f returns false; returns whether it ran to the end.
  template <class F> bool visitRing(const Vec3& p, long ring, F&& f) const {
    const Eigen::Array3d c = coord(p);
    for (long dx = -ring; dx <= ring; ++dx)
      for (long dy = -ring; dy <= ring; ++dy)
        for (long dz = -ring; dz <= ring; ++dz) {
          if (std::max({std::labs(dx), std::labs(dy), std::labs(dz)}) != ring) continue;
          for (std::size_t i = heads_[slot(key(c + Eigen::Array3d(dx, dy, dz)))]; i != kNone;
               i = next_[i])
            if (!f(i)) return false;
        }
    return true;
  }
  template <class F> bool visitNear(const Vec3& p, F&& f) const {
    return visitRing(p, 0, f) && visitRing(p, 1, f);
  }

private:
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

  Eigen::Array3d coord(const Vec3& p) const { return (p.array() * inv_).floor(); }
  static std::uint64_t key(const Eigen::Array3d& c) {
    auto bits = [](double v) {
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(v)) & 0x1FFFFF;
    };
    return bits(c.x()) | bits(c.y()) << 21 | bits(c.z()) << 42;
  }
  // Slot holding key k, or the empty slot where it would go (linear probing).
  std::size_t slot(std::uint64_t k) const {
    std::uint64_t h = k * 0x9E3779B97F4A7C15ull;
    std::size_t s = static_cast<std::size_t>(h ^ (h >> 29)) & (keys_.size() - 1);
    while (heads_[s] != kNone && keys_[s] != k) s = (s + 1) & (keys_.size() - 1);
    return s;
  }
  void rehash(std::size_t size) {
    std::vector<std::uint64_t> keys = std::move(keys_);
    std::vector<std::size_t> heads = std::move(heads_);
    keys_.assign(size, 0);
    heads_.assign(size, kNone);
    for (std::size_t i = 0; i < heads.size(); ++i)
      if (heads[i] != kNone) {
        const std::size_t s = slot(keys[i]);
        keys_[s] = keys[i], heads_[s] = heads[i];
      }
  }

  double inv_;
  std::size_t used_ = 0;
  std::vector<std::uint64_t> keys_;
  std::vector<std::size_t> heads_, next_;
};

std::vector<double> nearestDistances(const Points& pts) {
  std::vector<double> out;
  if (pts.size() < 2) return out;
  Vec3 lo = pts[0], hi = pts[0];
  for (const Vec3& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  Vec3 ext = hi - lo;
  std::sort(ext.data(), ext.data() + 3, std::greater<double>());
  if (!(ext[0] > 0)) return std::vector<double>(pts.size(), 0.0); // all coincide (or NaN)
  // Sized for points on a surface (about 4 per cell); volumes and curves merely search more rings.
  const double n = static_cast<double>(pts.size());
  const double h =
      std::max({2.0 * std::sqrt(ext[0] * ext[1] / n), 2.0 * ext[0] / n, 1e-9 * ext[0]});
  Grid grid(h);
  for (std::size_t i = 0; i < pts.size(); ++i) grid.insert(pts[i], i);
  const long max_ring = static_cast<long>(ext[0] / h) + 2;
  out.resize(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    // Anything beyond ring k is at least k * h away, so stop once best is within that.
    for (long ring = 0; ring <= max_ring && best > (ring - 1) * h; ++ring)
      grid.visitRing(pts[i], ring, [&](std::size_t j) {
        if (j != i) best = std::min(best, (pts[j] - pts[i]).norm());
        return true;
      });
    out[i] = best;
  }
  return out;
}

// Greedy Poisson-disk thinning: the forced points, then the candidates, are taken in order and
// dropped when closer than r * (shape(p) + shape(q)) / 2 to an already kept q. shape is in
// [1, shape_max] (empty = 1).
Points thin(const Points& forced, const Points& cand, double r, const Field& shape,
            double shape_max) {
  Grid grid(r * shape_max);
  Points kept;
  std::vector<double> radius;
  auto offer = [&](const Vec3& p) {
    const double rp = shape ? r * shape(p) : r;
    const bool free = grid.visitNear(p, [&](std::size_t j) {
      return (kept[j] - p).squaredNorm() >= 0.25 * (rp + radius[j]) * (rp + radius[j]);
    });
    if (!free) return;
    grid.insert(p, kept.size());
    kept.push_back(p);
    radius.push_back(rp);
  };
  for (const Vec3& p : forced) offer(p);
  for (const Vec3& p : cand) offer(p);
  return kept;
}

// Thins `cand` (after the `forced` points, which depend on the radius: edges, boundaries) with the
// radius adjusted until about n points remain. `area` only seeds the first radius guess.
Points thinToCount(const Points& cand, std::size_t n, double area,
                   const std::function<Points(double)>& forced = {}, const Field& shape = {},
                   double shape_max = 1.0) {
  if (n == 0) return {};
  double r = std::sqrt(kThinningDensity * area / static_cast<double>(n));
  Points best;
  double best_err = std::numeric_limits<double>::infinity();
  for (int iter = 0; iter < 10 && best_err > 0.02; ++iter) {
    Points kept = thin(forced ? forced(r) : Points{}, cand, r, shape, shape_max);
    const double ratio = static_cast<double>(kept.size()) / static_cast<double>(n);
    if (std::abs(ratio - 1.0) < best_err) best_err = std::abs(ratio - 1.0), best = std::move(kept);
    r *= std::sqrt(ratio); // the kept count scales like 1 / r^2
  }
  return best;
}

// The sample proper: thinned to blue noise, or the first n candidates, which are independent and
// area-uniform (accepted with probability 1 / shape^2 where the shape sets a density). Forced
// points (edges, borders) belong to the blue-noise construction only: a scanner has none.
Points pick(Sampling mode, const Points& cand, std::size_t n, double area,
            const std::function<Points(double)>& forced = {}, const Field& shape = {},
            double shape_max = 1.0, std::uint64_t seed = 0) {
  if (mode == Sampling::BlueNoise) return thinToCount(cand, n, area, forced, shape, shape_max);
  if (mode == Sampling::ScanLines) {
    // Lines y = j L, kScanAnisotropy times farther apart than the points along them.
    // 0.75: greedy thinning leaves points about 1.3 radii apart along a line.
    const double r = 0.75 * std::sqrt(area / (kScanAnisotropy * static_cast<double>(n)));
    const double line = kScanAnisotropy * r;
    Points band;
    for (const Vec3& p : cand)
      if (std::abs(p.y() - line * std::round(p.y() / line)) < 0.05 * line) band.push_back(p);
    return thin({}, band, r, shape, shape_max);
  }
  Rng rng(seed ^ 0xA5A5A5A5A5A5A5A5ull);
  Points out;
  out.reserve(n);
  for (const Vec3& p : cand) {
    if (out.size() == n) break;
    if (shape) {
      const double s = shape(p);
      if (rng.uniform() * s * s > 1.0) continue;
    }
    out.push_back(p);
  }
  return out;
}

// Scan lines keep only a band of the candidates (a tenth), so they need more.
std::size_t candidateCount(std::size_t n, Sampling mode) {
  const std::size_t per = kCandidatesPerPoint * (mode == Sampling::ScanLines ? 8 : 1);
  return std::max<std::size_t>(per * n, 2000);
}

Vec3 torusNormal(const Vec3& p, double R) {
  const double rho = std::hypot(p.x(), p.y());
  if (rho == 0) return Vec3::UnitZ();
  const Vec3 d((rho - R) * p.x() / rho, (rho - R) * p.y() / rho, p.z());
  return d.norm() > 0 ? Vec3(d.normalized()) : Vec3::UnitZ();
}

// A row of `count` tori (axis z) blended with a polynomial smooth minimum: a smooth closed surface
// of genus `count` whose distance function stays close to a true signed distance.
struct TorusChain {
  int count;
  double R, r, pitch, blend;

  double eval(const Vec3& p, Vec3& grad) const {
    double f = 0;
    for (int i = 0; i < count; ++i) {
      const Vec3 q(p.x() - (i - 0.5 * (count - 1)) * pitch, p.y(), p.z());
      const double rho = std::hypot(q.x(), q.y());
      const double dr = rho - R, len = std::hypot(dr, q.z());
      const double d = len - r;
      const Vec3 g = (rho > 0 && len > 0)
                         ? Vec3(Vec3(dr * q.x() / rho, dr * q.y() / rho, q.z()) / len)
                         : Vec3(Vec3::Zero());
      if (i == 0) {
        f = d, grad = g;
        continue;
      }
      // d smin / d f = h and d smin / d d = 1 - h for this polynomial form.
      const double h = std::clamp(0.5 + 0.5 * (d - f) / blend, 0.0, 1.0);
      f = d + h * (f - d) - blend * h * (1.0 - h);
      grad = h * grad + (1.0 - h) * g;
    }
    return f;
  }
  double halfLength() const { return 0.5 * (count - 1) * pitch + R + r; }
};

Sample torusChain(const TorusChain& chain, std::size_t n, std::uint64_t seed, Sampling mode) {
  Rng rng(seed);
  const double shell = 0.3 * chain.r, lx = chain.halfLength() + shell;
  const double ly = chain.R + chain.r + shell, lz = chain.r + shell;
  Points cand;
  const std::size_t want = candidateCount(n, mode);
  for (std::size_t tries = 0; cand.size() < want && tries < 100 * want; ++tries) {
    Vec3 p = rng.inBox(-Vec3(lx, ly, lz), Vec3(lx, ly, lz)), g;
    double f = chain.eval(p, g);
    if (std::abs(f) > shell) continue;
    // Newton steps onto the zero set; in the blend regions the function is not exactly a distance.
    for (int it = 0; it < 30 && std::abs(f) > 1e-13 && g.squaredNorm() > 1e-12; ++it) {
      p -= f * g / g.squaredNorm();
      f = chain.eval(p, g);
    }
    if (std::abs(f) <= 1e-12) cand.push_back(p);
  }
  Sample s;
  const double area = chain.count * 4.0 * kPi * kPi * chain.R * chain.r;
  s.points = pick(mode, cand, n, area);
  s.sampling = mode;
  s.outward = [chain](const Vec3& p) {
    Vec3 g;
    chain.eval(p, g);
    return g.norm() > 0 ? Vec3(g.normalized()) : Vec3::UnitZ();
  };
  // The smooth minimum's gradient is the blend of the tori's unit gradients, so its norm dips
  // below 1 only inside the blend regions; dividing by it corrects f to first order there.
  s.distance = [chain](const Vec3& p) {
    Vec3 g;
    const double f = std::abs(chain.eval(p, g)), norm = g.norm();
    return norm > 0 ? f / norm : f;
  };
  s.genus = chain.count;
  s.name = "genus" + std::to_string(chain.count);
  return s;
}

Vec3 cubeNormal(const Vec3& p) {
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(p[i]) > std::abs(p[axis])) axis = i;
  Vec3 n = Vec3::Zero();
  n[axis] = p[axis] < 0 ? -1.0 : 1.0;
  return n;
}

// Closest point of the slab core, the flat square [-a,a]^2 x {0}; the surface is its offset by h.
Vec3 slabCore(const Vec3& p, double a) {
  return {std::clamp(p.x(), -a, a), std::clamp(p.y(), -a, a), 0.0};
}

} // namespace

Sample sphere(std::size_t n, std::uint64_t seed, double radius, const Eigen::Vector3d& centre,
              Sampling mode) {
  Rng rng(seed);
  Points cand(candidateCount(n, mode));
  for (Vec3& p : cand) p = centre + radius * rng.onUnitSphere();
  Sample s;
  s.points = pick(mode, cand, n, 4.0 * kPi * radius * radius);
  s.sampling = mode;
  s.outward = [centre](const Vec3& p) { return Vec3((p - centre).normalized()); };
  s.distance = [centre, radius](const Vec3& p) { return std::abs((p - centre).norm() - radius); };
  s.name = "sphere";
  return s;
}

Sample torus(std::size_t n, std::uint64_t seed, double R, double r, Sampling mode) {
  Rng rng(seed);
  Points cand;
  while (cand.size() < candidateCount(n, mode)) {
    const double u = rng.uniform(0.0, 2.0 * kPi);
    const double v = rng.uniform(0.0, 2.0 * kPi);
    // Area element is proportional to R + r cos v: rejection makes the candidates area-uniform.
    if (rng.uniform() * (R + r) > R + r * std::cos(v)) continue;
    const double rho = R + r * std::cos(v);
    cand.emplace_back(rho * std::cos(u), rho * std::sin(u), r * std::sin(v));
  }
  Sample s;
  s.points = pick(mode, cand, n, 4.0 * kPi * kPi * R * r);
  s.sampling = mode;
  s.outward = [R](const Vec3& p) { return torusNormal(p, R); };
  s.distance = [R, r](const Vec3& p) {
    return std::abs(std::hypot(std::hypot(p.x(), p.y()) - R, p.z()) - r);
  };
  s.genus = 1;
  s.name = "torus";
  return s;
}

// Tube radius 0.5 and hole radius 0.5 (R = 1): for a given point count this balance maximises the
// thinnest feature measured in spacings. The pitch leaves the holes untouched by the neighbours.
Sample genus2(std::size_t n, std::uint64_t seed, Sampling mode) {
  return torusChain({2, 1.0, 0.5, 2.2, 0.25}, n, seed, mode);
}
Sample genus3(std::size_t n, std::uint64_t seed, Sampling mode) {
  return torusChain({3, 1.0, 0.5, 2.2, 0.25}, n, seed, mode);
}

Sample cube(std::size_t n, std::uint64_t seed, double side, Sampling mode) {
  const double h = 0.5 * side;
  Rng rng(seed);
  Points cand(candidateCount(n, mode));
  for (Vec3& p : cand) {
    const int face = std::min(5, static_cast<int>(6.0 * rng.uniform()));
    p = rng.inBox(Vec3::Constant(-h), Vec3::Constant(h));
    p[face / 2] = face % 2 ? h : -h;
  }
  auto edges = [h](double r) {
    Points f;
    for (int i = 0; i < 8; ++i) f.emplace_back(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h);
    const int m = std::max(1, static_cast<int>(2.0 * h / (1.2 * r)));
    for (int axis = 0; axis < 3; ++axis)
      for (int corner = 0; corner < 4; ++corner)
        for (int j = 1; j < m; ++j) {
          Vec3 p;
          p[axis] = -h + 2.0 * h * j / m;
          p[(axis + 1) % 3] = corner & 1 ? h : -h;
          p[(axis + 2) % 3] = corner & 2 ? h : -h;
          f.push_back(p);
        }
    return f;
  };
  Sample s;
  s.points = pick(mode, cand, n, 6.0 * side * side, edges);
  s.sampling = mode;
  s.outward = cubeNormal;
  s.distance = [h](const Vec3& p) {
    const Vec3 q = p.cwiseAbs() - Vec3::Constant(h); // per axis, how far outside the faces
    const double outside = q.cwiseMax(0.0).norm();
    return outside > 0 ? outside : -q.maxCoeff();
  };
  s.name = "cube";
  return s;
}

Sample planeWithHole(std::size_t n, std::uint64_t seed, Sampling mode) {
  constexpr double kHole = 0.35;
  Rng rng(seed);
  Points cand;
  while (cand.size() < candidateCount(n, mode)) {
    const Vec3 p = rng.inBox(Vec3(-1, -1, 0), Vec3(1, 1, 0));
    if (p.norm() > kHole) cand.push_back(p);
  }
  auto boundaries = [](double r) {
    Points f;
    const int m = std::max(1, static_cast<int>(2.0 / (1.2 * r)));
    const Vec3 corners[4] = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    for (int c = 0; c < 4; ++c)
      for (int j = 0; j < m; ++j)
        f.push_back(corners[c] + (corners[(c + 1) % 4] - corners[c]) * j / m);
    const int mc = std::max(3, static_cast<int>(2.0 * kPi * kHole / (1.2 * r)));
    for (int j = 0; j < mc; ++j)
      f.emplace_back(kHole * std::cos(2.0 * kPi * j / mc), kHole * std::sin(2.0 * kPi * j / mc),
                     0.0);
    return f;
  };
  Sample s;
  s.points = pick(mode, cand, n, 4.0 - kPi * kHole * kHole, boundaries);
  s.sampling = mode;
  s.outward = [](const Vec3&) { return Vec3::UnitZ(); };
  s.distance = [hole = kHole](const Vec3& p) {
    // Nearest point of the region in its plane: into the square, then out of the hole.
    Eigen::Vector2d q = p.head<2>().cwiseMax(-1.0).cwiseMin(1.0);
    const double radius = q.norm();
    if (radius < hole)
      q = radius > 0 ? Eigen::Vector2d(q * (hole / radius)) : Eigen::Vector2d(hole, 0.0);
    return std::hypot((p.head<2>() - q).norm(), p.z());
  };
  s.closed = false;
  s.name = "planeWithHole";
  return s;
}

Sample twoSpheres(std::size_t n, std::uint64_t seed, Sampling mode, double gap) {
  Sample a = sphere(n / 2, seed, 1.0, Vec3::Zero(), mode);
  Sample b = sphere(n - n / 2, seed ^ 0x9E3779B97F4A7C15ull, 1.0, Vec3::Zero(), mode);
  const double na = static_cast<double>(a.points.size()), nb = static_cast<double>(b.points.size());
  const double spacing = (meanSpacing(a.points) * na + meanSpacing(b.points) * nb) / (na + nb);
  const Vec3 offset(1.0 + 0.5 * gap * spacing, 0.0, 0.0);
  Sample s;
  for (const Vec3& p : a.points) s.points.push_back(p - offset);
  for (const Vec3& p : b.points) s.points.push_back(p + offset);
  s.outward = [offset](const Vec3& p) {
    return Vec3((p - (p.x() < 0 ? -offset : offset)).normalized());
  };
  s.distance = [offset](const Vec3& p) {
    return std::min(std::abs((p + offset).norm() - 1.0), std::abs((p - offset).norm() - 1.0));
  };
  s.components = 2;
  s.name = "twoSpheres";
  s.sampling = mode;
  return s;
}

Sample thinSlab(std::size_t n, std::uint64_t seed, Sampling mode) {
  constexpr double a = 1.0;
  // The offset h depends on the spacing, which depends (weakly) on the area and hence on h.
  double h =
      std::sqrt(kThinningDensity * 8.0 * a * a / static_cast<double>(std::max<std::size_t>(n, 1)));
  Sample s;
  for (int round = 0;; ++round) {
    Rng rng(seed);
    Points cand;
    while (cand.size() < candidateCount(n, mode)) {
      const Vec3 p =
          rng.inBox(-Vec3(a + 2 * h, a + 2 * h, 2 * h), Vec3(a + 2 * h, a + 2 * h, 2 * h));
      const Vec3 d = p - slabCore(p, a);
      // A shell of half-width h projected onto the offset surface is close to area-uniform.
      if (d.norm() > 1e-9 * h && d.norm() < 2 * h)
        cand.push_back(slabCore(p, a) + h * d.normalized());
    }
    const double area = 8.0 * a * a + 8.0 * a * kPi * h + 4.0 * kPi * h * h;
    s.points = pick(mode, cand, n, area);
    const double spacing = meanSpacing(s.points);
    if (round == 2 || spacing == 0) break; // spacing is 0 for fewer than two points
    // Sheets 2h = 4 spacings apart; the cap keeps tiny n (< ~50) from inflating it into a box.
    h = std::min(2.0 * spacing, 0.25 * a);
  }
  s.outward = [](const Vec3& p) {
    const Vec3 d = p - slabCore(p, a);
    return d.norm() > 0 ? Vec3(d.normalized()) : Vec3(0.0, 0.0, p.z() < 0 ? -1.0 : 1.0);
  };
  // The surface is the offset of a convex core, so the distance to it is the core's minus h.
  s.distance = [h](const Vec3& p) { return std::abs((p - slabCore(p, a)).norm() - h); };
  s.name = "thinSlab";
  s.sampling = mode;
  return s;
}

Sample nonUniformSphere(std::size_t n, std::uint64_t seed, Sampling mode) {
  Rng rng(seed);
  Points cand(candidateCount(n, mode));
  for (Vec3& p : cand) p = rng.onUnitSphere();
  // Spacing grows by 2 from z = -1 to z = +1, so the density falls by 4.
  const Field shape = [](const Vec3& p) { return std::exp2(0.5 * (p.z() + 1.0)); };
  const double effective_area = 2.0 * kPi * 0.75 / std::log(2.0); // integral of 1 / shape^2
  Sample s;
  s.points = pick(mode, cand, n, effective_area, {}, shape, 2.0, seed);
  s.sampling = mode;
  s.outward = [](const Vec3& p) { return Vec3(p.normalized()); };
  s.distance = [](const Vec3& p) { return std::abs(p.norm() - 1.0); };
  s.name = "nonUniformSphere";
  return s;
}

void addNoise(Sample& sample, double sigma_in_spacings, std::uint64_t seed) {
  Rng rng(seed);
  const double sigma = sigma_in_spacings * meanSpacing(sample.points);
  for (Vec3& p : sample.points) p += rng.normal() * sigma * sample.outward(p);
}

double meanSpacing(const Points& pts) {
  const std::vector<double> d = nearestDistances(pts);
  double sum = 0;
  for (double v : d) sum += v;
  return d.empty() ? 0.0 : sum / static_cast<double>(d.size());
}

double minSpacing(const Points& pts) {
  const std::vector<double> d = nearestDistances(pts);
  return d.empty() ? 0.0 : *std::min_element(d.begin(), d.end());
}

namespace {
std::vector<std::pair<std::string, Sampler>> samplersFor(Sampling m) {
  using N = std::size_t;
  using S = std::uint64_t;
  return {{"sphere", [m](N n, S s) { return sphere(n, s, 1.0, Vec3::Zero(), m); }},
          {"torus", [m](N n, S s) { return torus(n, s, 1.0, 0.4, m); }},
          {"genus2", [m](N n, S s) { return genus2(n, s, m); }},
          {"genus3", [m](N n, S s) { return genus3(n, s, m); }},
          {"cube", [m](N n, S s) { return cube(n, s, 1.0, m); }},
          {"planeWithHole", [m](N n, S s) { return planeWithHole(n, s, m); }},
          {"twoSpheres", [m](N n, S s) { return twoSpheres(n, s, m); }},
          {"thinSlab", [m](N n, S s) { return thinSlab(n, s, m); }},
          {"nonUniformSphere", [m](N n, S s) { return nonUniformSphere(n, s, m); }},
          // Partial views: what a scanner sees from one side, with ragged borders.
          {"spherePartial",
           [m](N n, S s) {
             return partialView(sphere(4 * n, s, 1.0, Vec3::Zero(), m), Vec3(3, 1, 2), s + 1);
           }},
          {"cubePartial",
           [m](N n, S s) { return partialView(cube(2 * n, s, 1.0, m), Vec3(3, 2, 2.5), s + 1); }}};
}
} // namespace

const std::vector<std::pair<std::string, Sampler>>& allSamplers(Sampling mode) {
  static const auto blue = samplersFor(Sampling::BlueNoise);
  static const auto random = samplersFor(Sampling::Random);
  static const auto scan = samplersFor(Sampling::ScanLines);
  return mode == Sampling::Random ? random : (mode == Sampling::ScanLines ? scan : blue);
}

const char* samplingName(Sampling mode) {
  return mode == Sampling::Random ? "random" : (mode == Sampling::ScanLines ? "scan" : "blue");
}

Sample partialView(const Sample& full, const Eigen::Vector3d& viewpoint, std::uint64_t seed) {
  Rng rng(seed);
  Sample s = full;
  s.points.clear();
  for (const Vec3& p : full.points) {
    const Vec3 to_eye = (viewpoint - p).normalized();
    // A grazing-angle cut-off that varies from point to point gives a ragged border.
    if (full.outward(p).dot(to_eye) > 0.1 + 0.3 * rng.uniform()) s.points.push_back(p);
  }
  s.closed = false;
  s.name = full.name + "Partial";
  return s;
}

void addOutliers(Sample& sample, double fraction, std::uint64_t seed) {
  if (sample.points.empty()) return;
  Rng rng(seed);
  Vec3 lo = sample.points[0], hi = lo;
  for (const Vec3& p : sample.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Vec3 margin = 0.1 * (hi - lo);
  const auto count = static_cast<std::size_t>(fraction * static_cast<double>(sample.points.size()));
  for (std::size_t i = 0; i < count; ++i)
    sample.points.push_back(rng.inBox(lo - margin, hi + margin));
}

} // namespace pcl_ipd_test
