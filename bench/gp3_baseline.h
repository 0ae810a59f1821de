#pragma once
/// \file gp3_baseline.h
/// \brief PCL's greedy projection as a PCL user runs it, for side-by-side timings.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/Vertices.h>

#include <vector>

namespace pcl_ipd_bench {

struct Gp3Run {
  std::vector<pcl::Vertices> polygons;
  double spacing = 0; ///< mean nearest-neighbour distance the parameters were scaled from
  double normals_seconds = 0;
  double mesh_seconds = 0;
};

/// NormalEstimationOMP (k = 20) and GreedyProjectionTriangulation with the tutorial parameters
/// scaled from the mean spacing: radius 5.5 spacings, mu 2.5, 100 neighbours, 45/10/120 degrees.
Gp3Run runGp3(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud);

} // namespace pcl_ipd_bench
