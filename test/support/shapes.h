// Seeded, deterministic point samplers of analytic shapes for the pcl_ipd tests.
//
// Two samplings of each shape. Blue noise (greedy Poisson-disk thinning of a dense candidate set)
// is the easy case. Random (independent, area-uniform points) has the clusters and gaps of real
// scans: it is where spurious holes and handles show, so the topology tests run on both. Randomness
// comes from std::mt19937_64 with hand-written uniform/normal transforms: the std distributions are
// not specified bit-for-bit, so they would make the samples differ between standard libraries.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace pcl_ipd_test {

// Re-declared identically in every support header so that each header can be included alone.
using Points = std::vector<Eigen::Vector3d>;
using Triangles = std::vector<std::array<int, 3>>;

enum class Sampling {
  BlueNoise, ///< near-uniform: no two points closer than about half the mean spacing
  Random,    ///< independent uniform points on the area (density-weighted where a shape has one)
  ScanLines, ///< blue noise along the lines y = const, 3 times farther apart than the points
};

struct Sample {
  Points points;
  // Unit outward normal of the surface near a point; defined everywhere near the surface, so it can
  // be evaluated at triangle centroids of a reconstruction (see outwardFraction()).
  std::function<Eigen::Vector3d(const Eigen::Vector3d&)> outward;
  // Unsigned distance from any point to the sampled surface (the noise-free one: addNoise() leaves
  // it unchanged), for measuring how far a reconstruction strays from the truth. Exact for every
  // sampler except genus2/genus3, whose blended implicit surface has no closed-form distance: there
  // it is |f| / |grad f|, the first-order estimate, accurate to a few percent within a tube radius.
  std::function<double(const Eigen::Vector3d&)> distance;
  int genus = 0; // total over all components
  int components = 1;
  bool closed = true;
  std::string name;
  Sampling sampling = Sampling::BlueNoise;
};

// n is the approximate point count: the result is within +-15% of it, typically within 2%.
// Cost is roughly linear, about 1 s per 100k points.
Sample sphere(std::size_t n, std::uint64_t seed, double radius = 1.0,
              const Eigen::Vector3d& centre = Eigen::Vector3d::Zero(),
              Sampling mode = Sampling::BlueNoise);
Sample torus(std::size_t n, std::uint64_t seed, double R = 1.0, double r = 0.4,
             Sampling mode = Sampling::BlueNoise);
// A row of two / three smoothly blended tori. Tube and hole diameters are both >= 8 mean spacings
// at n = 3000 (they scale with sqrt(n)).
Sample genus2(std::size_t n, std::uint64_t seed, Sampling mode = Sampling::BlueNoise);
Sample genus3(std::size_t n, std::uint64_t seed, Sampling mode = Sampling::BlueNoise);
// Axis-aligned cube centred at the origin; all 8 corners and evenly spaced points on the 12 edges
// are included so that the sharp features are present in the data.
Sample cube(std::size_t n, std::uint64_t seed, double side = 1.0,
            Sampling mode = Sampling::BlueNoise);
// [-1,1]^2 at z = 0 minus the disk of radius 0.35; both boundaries carry evenly spaced points.
// Open surface (closed = false), genus 0, two boundary loops.
Sample planeWithHole(std::size_t n, std::uint64_t seed, Sampling mode = Sampling::BlueNoise);
// Two unit spheres on the x axis whose surfaces are `gap` mean spacings apart: at 3 spacings
// every kNN list near the gap reaches the other sphere.
Sample twoSpheres(std::size_t n, std::uint64_t seed, Sampling mode = Sampling::BlueNoise,
                  double gap = 3.0);
// A flat square of half-width 1 in the xy plane offset by h (two sheets joined by half-cylinder
// rims), with h chosen so that the sheets are 4 mean spacings apart. h is capped at 0.25, which
// only matters below n ~ 50.
Sample thinSlab(std::size_t n, std::uint64_t seed, Sampling mode = Sampling::BlueNoise);
// Unit sphere whose point density varies smoothly by a factor 4 between the poles (z = +1 sparse).
Sample nonUniformSphere(std::size_t n, std::uint64_t seed, Sampling mode = Sampling::BlueNoise);

using Sampler = std::function<Sample(std::size_t, std::uint64_t)>;
// Every sampler above with its default shape parameters, by name, in a fixed order.
const std::vector<std::pair<std::string, Sampler>>&
allSamplers(Sampling mode = Sampling::BlueNoise);
// "blue", "random" or "scan", as in test names and bench labels.
const char* samplingName(Sampling mode);

// The part of `full` seen from `viewpoint` (outward normal towards it, beyond a grazing angle
// that varies from point to point, so that the border is ragged); no occlusion, so meant for
// convex shapes. Open (closed = false), name + "Partial".
Sample partialView(const Sample& full, const Eigen::Vector3d& viewpoint, std::uint64_t seed);
// Adds fraction * size() points uniform in the bounding box grown by 10 % on each side.
void addOutliers(Sample& sample, double fraction, std::uint64_t seed);

// Gaussian displacement along outward(p), sigma = sigma_in_spacings * meanSpacing(points).
void addNoise(Sample& sample, double sigma_in_spacings, std::uint64_t seed);

// Mean distance from each point to its nearest other point (0 for fewer than 2 points).
double meanSpacing(const Points& pts);
// Smallest nearest-neighbour distance (0 for fewer than 2 points).
double minSpacing(const Points& pts);

} // namespace pcl_ipd_test
