// Meshes a small closed sample through the installed library and checks the result is closed.
#include <pcl_ipd/improved_ipd.h>

#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>

int main() {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  const int n = 800;
  for (int i = 0; i < n; ++i) { // Fibonacci sphere
    const double z = 1 - 2.0 * (i + 0.5) / n, r = std::sqrt(1 - z * z);
    const double phi = i * M_PI * (3 - std::sqrt(5.0));
    cloud->push_back(pcl::PointXYZ(r * std::cos(phi), r * std::sin(phi), z));
  }
  pcl::ImprovedIPD<pcl::PointXYZ> ipd;
  ipd.setInputCloud(cloud);
  pcl::PolygonMesh mesh;
  ipd.reconstruct(mesh);
  std::printf("%zu triangles, %zu boundary loops\n", mesh.polygons.size(),
              ipd.getBoundaryLoops().size());
  return mesh.polygons.size() == 2 * n - 4 && ipd.getBoundaryLoops().empty() ? 0 : 1;
}
