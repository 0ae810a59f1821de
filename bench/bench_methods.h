#pragma once
/// \file bench_methods.h
/// \brief The compared reconstruction methods behind one interface, PCL-free for the callers.

#include <Eigen/Core>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace pcl_ipd_bench {

/// IpdKdTree: ImprovedIPD on PCL's FLANN k-d tree (setSearchMethod) instead of its own kNN;
/// only on request, to show what the engine's own search saves.
/// CgalScaleSpace: CGAL's scale-space reconstruction, whose facets are laid on the raw points.
/// IpdOneBlock: ImprovedIPD grown as one block (block_points = 0), only on request, to show
/// what the seams between blocks cost and what the parallel growth saves.
enum class Method { Ipd, Gp3, Cgal, IpdKdTree, CgalScaleSpace, IpdOneBlock, IpdSensor };

/// ImprovedIPD's block size for Ipd and IpdKdTree (setBlockPoints); below 0 keeps the library's
/// default. Set before the runs: each runs in a forked child, which inherits it.
void setIpdBlockPoints(int points);

/// "ipd", "gp3", "cgal", "ipd-kdtree", "cgal-ss", "ipd-1block", "ipd-sensor": --methods and the
/// CSV
const char* methodKey(Method m);
const char* methodName(Method m); ///< as the report shows it
/// How the method is run (parameters, search structure), one sentence for the report.
std::string methodDescription(Method m);
/// Whether this build can run m (CGAL is optional).
bool methodAvailable(Method m);
std::vector<Method> allMethods();
/// What runs without --methods: every available method but IpdKdTree and IpdOneBlock.
bool methodByDefault(Method m);

struct StageTime {
  const char* name; ///< a string literal: stageNames() lists them all
  double seconds;
};
/// Every stage name any method reports, in report order.
const std::vector<const char*>& stageNames();

/// One method on one input. The constructor converts the points into the method's own input
/// format, so that what run() allocates and spends is the method's cost alone, as for a user who
/// already holds the data that way.
class Runner {
public:
  virtual ~Runner() = default;
  /// The measured part: reconstruction in the method's native output format.
  virtual void run() = 0;
  virtual std::vector<StageTime> stages() const = 0;
  /// The result as indices into the points, converted after the measurement.
  virtual std::vector<std::array<int, 3>> triangles() const = 0;
};

/// `sensor`: where a scan was seen from, for IpdSensor (which needs it).
std::unique_ptr<Runner> makeRunner(Method m, const std::vector<Eigen::Vector3d>& points,
                                   const Eigen::Vector3d* sensor = nullptr);

} // namespace pcl_ipd_bench
