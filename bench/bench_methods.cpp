// The only translation unit of the bench that includes ImprovedIPD and the PCL search headers.
#include "bench_methods.h"

#include "gp3_baseline.h"
#ifdef PCL_IPD_BENCH_HAVE_CGAL
#include "cgal_baseline.h"
#endif

#include <pcl_ipd/improved_ipd.h>

#include <pcl/search/kdtree.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace pcl_ipd_bench {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr toCloud(const std::vector<Eigen::Vector3d>& points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(points.size());
  for (const Eigen::Vector3d& p : points)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
  return cloud;
}

std::vector<std::array<int, 3>> toTriangles(const std::vector<pcl::Vertices>& polygons) {
  std::vector<std::array<int, 3>> t;
  t.reserve(polygons.size());
  for (const auto& p : polygons) {
    // Neither method makes anything but triangles; a polygon that is not one is a defect the
    // checker should see, as a degenerate face, rather than a reason to stop.
    std::array<int, 3> tri{-1, -1, -1};
    for (std::size_t s = 0; s < 3 && s < p.vertices.size(); ++s)
      tri[s] = static_cast<int>(p.vertices[s]);
    t.push_back(tri);
  }
  return t;
}

int g_block_points = -1;

class IpdRunner : public Runner {
public:
  IpdRunner(const std::vector<Eigen::Vector3d>& points, bool pcl_tree, bool one_block = false,
            const Eigen::Vector3d* sensor = nullptr)
      : cloud_(toCloud(points)), pcl_tree_(pcl_tree), one_block_(one_block),
        has_sensor_(sensor != nullptr), sensor_(sensor ? *sensor : Eigen::Vector3d::Zero()) {}
  void run() override {
    pcl::ImprovedIPD<pcl::PointXYZ> ipd; // default parameters
    if (has_sensor_) ipd.setViewpoint(sensor_);
    if (one_block_)
      ipd.setBlockPoints(0);
    else if (g_block_points >= 0)
      ipd.setBlockPoints(g_block_points);
    ipd.setInputCloud(cloud_);
    if (pcl_tree_)
      ipd.setSearchMethod(
          pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    ipd.reconstruct(polygons_);
    times_ = ipd.getRunSummary().times;
    const pcl_ipd::Result& summary = ipd.getRunSummary();
    if (!summary.ok)
      throw std::runtime_error(summary.message.empty() ? "no mesh" : summary.message);
  }
  std::vector<StageTime> stages() const override {
    return {{"neighbours", times_.neighbours},
            {"preparation", times_.preparation},
            {"growth", times_.growth},
            {"holes", times_.holes},
            {"output", times_.output}};
  }
  std::vector<std::array<int, 3>> triangles() const override { return toTriangles(polygons_); }

private:
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud_;
  bool pcl_tree_;
  bool one_block_;
  bool has_sensor_;
  Eigen::Vector3d sensor_;
  std::vector<pcl::Vertices> polygons_;
  pcl_ipd::StageTimes times_;
};

class Gp3Runner : public Runner {
public:
  explicit Gp3Runner(const std::vector<Eigen::Vector3d>& points) : cloud_(toCloud(points)) {}
  void run() override { run_ = runGp3(cloud_); }
  std::vector<StageTime> stages() const override {
    return {{"normals", run_.normals_seconds}, {"mesh", run_.mesh_seconds}};
  }
  std::vector<std::array<int, 3>> triangles() const override { return toTriangles(run_.polygons); }

private:
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud_;
  Gp3Run run_;
};

#ifdef PCL_IPD_BENCH_HAVE_CGAL
class CgalRunner : public Runner {
public:
  // CGAL takes the double positions as they are: they already hold float values (bench_inputs).
  CgalRunner(const std::vector<Eigen::Vector3d>& points, bool scale_space)
      : points_(points), scale_space_(scale_space) {}
  void run() override {
    run_ = scale_space_ ? runCgalScaleSpace(points_) : runCgalAdvancingFront(points_);
  }
  std::vector<StageTime> stages() const override {
    if (scale_space_) return {{"smoothing", run_.delaunay_seconds}, {"mesh", run_.mesh_seconds}};
    return {{"delaunay", run_.delaunay_seconds}, {"mesh", run_.mesh_seconds}};
  }
  std::vector<std::array<int, 3>> triangles() const override { return run_.triangles; }

private:
  const std::vector<Eigen::Vector3d>& points_;
  bool scale_space_;
  CgalRun run_;
};
#endif

} // namespace

void setIpdBlockPoints(int points) {
  g_block_points = points;
}

const char* methodKey(Method m) {
  switch (m) {
  case Method::Ipd:
    return "ipd";
  case Method::Gp3:
    return "gp3";
  case Method::Cgal:
    return "cgal";
  case Method::IpdKdTree:
    return "ipd-kdtree";
  case Method::CgalScaleSpace:
    return "cgal-ss";
  case Method::IpdOneBlock:
    return "ipd-1block";
  case Method::IpdSensor:
    return "ipd-sensor";
  }
  return "?";
}

const char* methodName(Method m) {
  switch (m) {
  case Method::Ipd:
    return "ImprovedIPD";
  case Method::Gp3:
    return "GP3 + normals";
  case Method::Cgal:
    return "CGAL advancing front";
  case Method::IpdKdTree:
    return "ImprovedIPD + PCL KdTree";
  case Method::CgalScaleSpace:
    return "CGAL scale space";
  case Method::IpdOneBlock:
    return "ImprovedIPD, one block";
  case Method::IpdSensor:
    return "ImprovedIPD, seen from the sensor";
  }
  return "?";
}

std::string methodDescription(Method m) {
  switch (m) {
  case Method::Ipd:
  case Method::IpdKdTree:
  case Method::IpdOneBlock:
  case Method::IpdSensor: {
    const pcl_ipd::Parameters d;
    const int blocks = g_block_points >= 0 ? g_block_points : d.block_points;
    char text[480];
    std::snprintf(
        text, sizeof(text),
        "`pcl::ImprovedIPD<pcl::PointXYZ>` with default parameters (k = %d, theta = "
        "%g°, holes of up to %d edges closed, clouds of 1.5 x %d points or more grown in "
        "blocks of about %d in parallel), no normals, %s",
        d.k_nearest, d.theta * 180.0 / M_PI, d.max_hole_edges, blocks, blocks,
        m == Method::IpdKdTree     ? "kNN from a `pcl::search::KdTree` given to setSearchMethod"
        : m == Method::IpdOneBlock ? "the engine's own kNN, and every cloud grown as one block "
                                     "(`block_points = 0`)"
        : m == Method::IpdSensor
            ? "the engine's own kNN, and `setViewpoint` at the scan's PCD VIEWPOINT: seeds face "
              "it, and no triangle faces away from it (docs/algorithm.md §4 rule 10); run on the "
              "files that are one scan each only"
            : "no search method set (the engine's own k-d tree kNN)");
    return text;
  }
  case Method::Gp3:
    return "`pcl::NormalEstimationOMP` (k = 20), then `pcl::GreedyProjectionTriangulation` with "
           "the PCL tutorial's parameters scaled to the mean spacing s: radius 5.5 s, mu 2.5, "
           "100 neighbours, max surface angle 45°, triangle angles 10°..120°, no normal "
           "consistency, so the triangles follow the unoriented normals and many edges come out "
           "flipped (bench/gp3_baseline.cpp). The total also holds the spacing estimate (10k "
           "nearest-neighbour queries) that sets the radius, which neither stage includes";
  case Method::Cgal:
    return "`CGAL::Advancing_front_surface_reconstruction` with its default parameters "
           "(radius_ratio_bound 5, beta 0.52) on a `Delaunay_triangulation_3` over the "
           "exact-predicates kernel (bench/cgal_baseline.cpp); GPL, benchmark-only";
  case Method::CgalScaleSpace:
    return "`CGAL::Scale_space_surface_reconstruction_3`: 4 iterations of the "
           "`Weighted_PCA_smoother` (defaults), the `Advancing_front_mesher` (defaults) on the "
           "smoothed points, facets written on the raw points, as CGAL's manual shows it "
           "(bench/cgal_baseline.cpp); GPL, benchmark-only";
  }
  return "?";
}

bool methodAvailable(Method m) {
#ifdef PCL_IPD_BENCH_HAVE_CGAL
  (void)m;
  return true;
#else
  return m != Method::Cgal && m != Method::CgalScaleSpace;
#endif
}

std::vector<Method> allMethods() {
  return {Method::Ipd,       Method::Gp3,         Method::Cgal,     Method::CgalScaleSpace,
          Method::IpdKdTree, Method::IpdOneBlock, Method::IpdSensor};
}

bool methodByDefault(Method m) {
  return methodAvailable(m) && m != Method::IpdKdTree && m != Method::IpdOneBlock;
}

const std::vector<const char*>& stageNames() {
  static const std::vector<const char*> names = {"neighbours", "preparation", "growth",
                                                 "holes",      "output",      "normals",
                                                 "delaunay",   "smoothing",   "mesh"};
  return names;
}

std::unique_ptr<Runner> makeRunner(Method m, const std::vector<Eigen::Vector3d>& points,
                                   const Eigen::Vector3d* sensor) {
  switch (m) {
  case Method::Ipd:
    return std::make_unique<IpdRunner>(points, false);
  case Method::IpdKdTree:
    return std::make_unique<IpdRunner>(points, true);
  case Method::IpdOneBlock:
    return std::make_unique<IpdRunner>(points, false, true);
  case Method::IpdSensor:
    if (!sensor) throw std::logic_error("ipd-sensor needs a scan's sensor");
    return std::make_unique<IpdRunner>(points, false, false, sensor);
  case Method::Gp3:
    return std::make_unique<Gp3Runner>(points);
  case Method::Cgal:
  case Method::CgalScaleSpace:
#ifdef PCL_IPD_BENCH_HAVE_CGAL
    return std::make_unique<CgalRunner>(points, m == Method::CgalScaleSpace);
#else
    break;
#endif
  }
  throw std::logic_error(std::string("method not built in: ") + methodKey(m));
}

} // namespace pcl_ipd_bench
