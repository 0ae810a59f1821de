#include "load_pcd.h"

#include "cli_support.h"

namespace pcl_ipd_bench {

std::string loadPcdPoints(const std::string& path, std::vector<Eigen::Vector3d>& points,
                          Eigen::Vector3d* origin) {
  points.clear();
  pcl::PCLPointCloud2 blob;
  pcl_ipd_cli::LoadInfo info;
  std::string problem = pcl_ipd_cli::loadCloud(path, blob, &info);
  if (!problem.empty()) return problem;
  const double* at = info.viewpoint.origin;
  if (origin) *origin = Eigen::Vector3d(at[0], at[1], at[2]);
  const pcl_ipd_cli::FieldLayout layout = pcl_ipd_cli::findFields(blob);
  if (!layout.hasXYZ())
    return "'" + path + "' has no x, y and z fields (it has: " + pcl_ipd_cli::fieldNames(blob) +
           ")";
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl_ipd_cli::toPointCloud(blob, layout, cloud);
  points.reserve(cloud.size());
  for (const auto& p : cloud) points.push_back(p.getVector3fMap().cast<double>());
  return {};
}

} // namespace pcl_ipd_bench
