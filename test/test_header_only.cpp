// A point type the library does not instantiate: the template must work from the headers alone.
#define PCL_NO_PRECOMPILE
#include <pcl_ipd/impl/improved_ipd.hpp>
#include <pcl_ipd/improved_ipd.h>

#include "run_ipd.h"

#include <support/mesh_checker.h>
#include <support/shapes.h>

#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

namespace pcl_ipd_test {

struct EIGEN_ALIGN16 ScanPoint {
  PCL_ADD_POINT4D;
  float confidence;
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};

} // namespace pcl_ipd_test

POINT_CLOUD_REGISTER_POINT_STRUCT(pcl_ipd_test::ScanPoint,
                                  (float, x, x)(float, y, y)(float, z, z)(float, confidence,
                                                                          confidence))

namespace pcl_ipd_test {

MeshReport reconstructCustomPointType(const Sample& s) {
  pcl::PointCloud<ScanPoint>::Ptr cloud(new pcl::PointCloud<ScanPoint>);
  for (const auto& p : s.points) {
    ScanPoint q;
    q.x = static_cast<float>(p.x());
    q.y = static_cast<float>(p.y());
    q.z = static_cast<float>(p.z());
    q.confidence = 1;
    cloud->push_back(q);
  }
  pcl::ImprovedIPD<ScanPoint> ipd;
  const IpdRun r = reconstruct<ScanPoint>(cloud, ipd);
  return checkMesh(toPoints(*cloud), r.triangles);
}

} // namespace pcl_ipd_test
