// The seeded random numbers of the test samplers: std::mt19937_64 with hand-written uniform and
// normal transforms, because the std distributions are not specified bit-for-bit and would make
// the samples differ between standard libraries.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <random>

namespace pcl_ipd_test {

class Rng {
public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  double uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; } // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() { // Box-Muller
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double radius = std::sqrt(-2.0 * std::log(1.0 - uniform()));
    const double angle = 2.0 * 3.14159265358979323846 * uniform();
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }
  // Coordinates are drawn in separate statements: the evaluation order of function arguments is
  // unspecified (GCC and Clang differ), which would make samples depend on the compiler.
  Eigen::Vector3d inBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = uniform(lo[i], hi[i]);
    return v;
  }
  Eigen::Vector3d onUnitSphere() {
    for (;;) {
      Eigen::Vector3d v;
      for (int i = 0; i < 3; ++i) v[i] = normal();
      if (v.squaredNorm() > 1e-20) return v.normalized();
    }
  }

private:
  std::mt19937_64 gen_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

} // namespace pcl_ipd_test
