#pragma once
// Runs pcl::ImprovedIPD on plain point arrays and hands back the triangles for the checker.

#include <pcl_ipd/improved_ipd.h>
#include <support/mesh_checker.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace pcl_ipd_test {

inline pcl::PointCloud<pcl::PointXYZ>::Ptr toCloud(const Points& pts) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(pts.size());
  for (const auto& p : pts)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
  return cloud;
}

inline Triangles toTriangles(const std::vector<pcl::Vertices>& polygons) {
  Triangles t;
  t.reserve(polygons.size());
  for (const auto& p : polygons)
    t.push_back({static_cast<int>(p.vertices.at(0)), static_cast<int>(p.vertices.at(1)),
                 static_cast<int>(p.vertices.at(2))});
  return t;
}

/// Positions as the library saw them (float), so that checks see exactly the meshed geometry.
template <typename PointT> Points toPoints(const pcl::PointCloud<PointT>& cloud) {
  Points p;
  p.reserve(cloud.size());
  for (const auto& q : cloud) p.push_back(q.getVector3fMap().template cast<double>());
  return p;
}

struct IpdRun {
  Triangles triangles;
  std::vector<pcl_ipd::PointState> states;
  std::vector<int> parts;
  std::vector<pcl::Indices> loops;
  pcl_ipd::Result summary;
};

template <typename PointT>
IpdRun reconstruct(const typename pcl::PointCloud<PointT>::Ptr& cloud,
                   pcl::ImprovedIPD<PointT>& ipd) {
  ipd.setInputCloud(cloud);
  std::vector<pcl::Vertices> polygons;
  ipd.reconstruct(polygons);
  return {toTriangles(polygons), ipd.getPointStateValues(), ipd.getPartIDs(),
          ipd.getBoundaryLoops(), ipd.getRunSummary()};
}

inline IpdRun reconstruct(const Points& pts, const pcl_ipd::Parameters& params = {}) {
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  ipd.setParameters(params);
  return reconstruct<pcl::PointXYZ>(toCloud(pts), ipd);
}

} // namespace pcl_ipd_test
