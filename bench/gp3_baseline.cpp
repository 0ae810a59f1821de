#include "gp3_baseline.h"

#include <pcl/common/io.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

namespace pcl_ipd_bench {
namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace

Gp3Run runGp3(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud) {
  Gp3Run run;
  auto t0 = std::chrono::steady_clock::now();
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(tree);
  ne.setKSearch(20);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  pcl::PointCloud<pcl::PointNormal>::Ptr with(new pcl::PointCloud<pcl::PointNormal>);
  pcl::concatenateFields(*cloud, normals, *with);
  run.normals_seconds = since(t0);

  // The spacing is what a user would measure first to pick the radius; not part of the timing.
  pcl::Indices nn;
  std::vector<float> d2;
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t p = 0; p < cloud->size(); p += std::max<std::size_t>(1, cloud->size() / 10000))
    if (tree->nearestKSearch((*cloud)[p], 2, nn, d2) == 2) {
      sum += std::sqrt(d2[1]);
      ++count;
    }
  run.spacing = count ? sum / static_cast<double>(count) : 0;

  t0 = std::chrono::steady_clock::now();
  pcl::search::KdTree<pcl::PointNormal>::Ptr tree2(new pcl::search::KdTree<pcl::PointNormal>);
  pcl::GreedyProjectionTriangulation<pcl::PointNormal> gp3;
  gp3.setSearchRadius(5.5 * run.spacing);
  gp3.setMu(2.5);
  gp3.setMaximumNearestNeighbors(100);
  gp3.setMaximumSurfaceAngle(M_PI / 4);
  gp3.setMinimumAngle(M_PI / 18);
  gp3.setMaximumAngle(2 * M_PI / 3);
  gp3.setNormalConsistency(false);
  gp3.setInputCloud(with);
  gp3.setSearchMethod(tree2);
  gp3.reconstruct(run.polygons);
  run.mesh_seconds = since(t0);
  return run;
}

} // namespace pcl_ipd_bench
