// Explicit instantiation: users of these point types compile none of the template.
#include <pcl_ipd/impl/improved_ipd.hpp>

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

#define PCL_IPD_POINT_TYPES                                                                        \
  (pcl::PointXYZ)(pcl::PointXYZI)(pcl::PointXYZRGB)(pcl::PointXYZRGBA)(pcl::PointNormal)(          \
      pcl::PointXYZRGBNormal)(pcl::PointXYZINormal)(pcl::PointXYZLNormal)(pcl::PointWithViewpoint)

PCL_INSTANTIATE(ImprovedIPD, PCL_IPD_POINT_TYPES)
