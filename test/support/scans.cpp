#include "support/scans.h"

#include "support/rng.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace pcl_ipd_test {
namespace {

using Vec3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Distance along the unit ray d from the origin to the first hit, or infinity.
using Hit = std::function<double(const Vec3& d)>;

Hit sphereHit(const Vec3& c, double r) {
  return [c, r](const Vec3& d) {
    const double b = d.dot(c), disc = b * b - (c.squaredNorm() - r * r);
    if (disc < 0) return std::numeric_limits<double>::infinity();
    const double t = b - std::sqrt(disc);
    return t > 0 ? t : std::numeric_limits<double>::infinity();
  };
}

Hit boxHit(const Vec3& lo, const Vec3& hi) {
  return [lo, hi](const Vec3& d) {
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
      if (std::abs(d[i]) < 1e-15) {
        if (0 < lo[i] || 0 > hi[i]) return std::numeric_limits<double>::infinity();
        continue;
      }
      double a = lo[i] / d[i], b = hi[i] / d[i];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
    }
    return t0 <= t1 && t0 > 0 ? t0 : std::numeric_limits<double>::infinity();
  };
}

// A plane n.x = off, hit from the origin's side.
Hit planeHit(const Vec3& n, double off) {
  return [n, off](const Vec3& d) {
    const double den = n.dot(d);
    const double t = std::abs(den) > 1e-15 ? off / den : -1;
    return t > 0 ? t : std::numeric_limits<double>::infinity();
  };
}

struct Scene {
  std::vector<Hit> solids;
  std::vector<bool> floating;
};

ImageScan cast(const Scene& scene, int width, int height, std::uint64_t seed, const ScanFaults& f,
               const std::function<Vec3(double u, double v)>& ray) {
  ImageScan s;
  s.width = width;
  s.height = height;
  s.floating = scene.floating;
  s.points.assign(static_cast<std::size_t>(width) * height, Vec3::Constant(kNaN));
  s.solid.assign(s.points.size(), -1);
  Rng rng(seed);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      // Drawn for every pixel, in a fixed order, so that one fault does not shift the others.
      const double du = rng.normal(), dv = rng.normal(), dr = rng.normal(), drop = rng.uniform();
      const Vec3 d = ray(u + f.lateral_noise * du, v + f.lateral_noise * dv).normalized();
      double best = std::numeric_limits<double>::infinity();
      int hit = -1;
      for (std::size_t k = 0; k < scene.solids.size(); ++k) {
        const double t = scene.solids[k](d);
        if (t < best) {
          best = t;
          hit = static_cast<int>(k);
        }
      }
      if (hit < 0 || drop < f.dropout) continue;
      const std::size_t p = static_cast<std::size_t>(v) * width + u;
      s.points[p] = d * best * (1.0 + f.range_noise * dr);
      s.solid[p] = hit;
    }
  return s;
}

} // namespace

ImageScan depthCameraScan(int width, int height, std::uint64_t seed, const ScanFaults& faults) {
  Scene scene;
  scene.solids = {planeHit(Vec3::UnitZ(), 4.0),                         // wall
                  planeHit(Vec3::UnitY(), 1.0),                         // floor, meets the wall
                  sphereHit(Vec3(0.4, 0.1, 2.2), 0.45),                 // floating
                  boxHit(Vec3(-1.0, -0.5, 2.4), Vec3(-0.4, 0.1, 3.0))}; // floating
  scene.floating = {false, false, true, true};
  const double f = 0.5 * width / std::tan(30.0 * kPi / 180.0);
  const double cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
  return cast(scene, width, height, seed, faults,
              [=](double u, double v) { return Vec3((u - cx) / f, (v - cy) / f, 1.0); });
}

ImageScan lidarRangeImage(int rings, int columns, std::uint64_t seed, const ScanFaults& faults) {
  // The yard: its floor and walls (which meet) seen from inside; rays leaving through the open
  // top hit nothing.
  const Vec3 lo(-12, -8, -1.7), hi(12, 8, 2.5);
  const Hit yard = [lo, hi](const Vec3& d) {
    double t = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
      if (std::abs(d[i]) < 1e-15) continue;
      t = std::min(t, (d[i] > 0 ? hi[i] : lo[i]) / d[i]);
    }
    return (d * t).z() >= hi.z() - 1e-9 ? std::numeric_limits<double>::infinity() : t;
  };
  Scene scene;
  scene.solids = {yard, sphereHit(Vec3(4, 2, 0), 0.8),
                  boxHit(Vec3(-5, -3, -0.8), Vec3(-3, -1.5, 0.6))};
  scene.floating = {false, true, true};
  return cast(scene, columns, rings, seed, faults, [=](double u, double v) {
    const double el = (5.0 - 30.0 * v / (rings - 1)) * kPi / 180.0;
    const double az = 2.0 * kPi * u / columns;
    return Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  });
}

} // namespace pcl_ipd_test
