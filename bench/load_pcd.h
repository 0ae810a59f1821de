#pragma once
/// \file load_pcd.h
/// \brief PCD reading for the bench, in a translation unit of its own because it needs PCL's io.

#include <Eigen/Core>

#include <string>
#include <vector>

namespace pcl_ipd_bench {

/// Positions of every point of a PCD file (non-finite ones included, as stored), and if
/// `origin` is given, the VIEWPOINT's origin (0, 0, 0 when the header has none).
/// \return an empty string on success, else what went wrong.
std::string loadPcdPoints(const std::string& path, std::vector<Eigen::Vector3d>& points,
                          Eigen::Vector3d* origin = nullptr);

} // namespace pcl_ipd_bench
