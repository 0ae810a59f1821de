#pragma once
/// \file cli_support.h
/// \brief Loading, conversion and mesh writing shared by pcl_ipd_reconstruct and pcl_ipd_bench.
///
/// The readers and writers are our own rather than pcl::io's. PCL 1.13's loadPCDFile and
/// loadPLYFile crash, hang or abort on damaged or hostile files (an empty or truncated .pcd
/// segfaults, a directory named x.pcd hangs, `element vertex 4294967296` trips an assertion,
/// lying header counts throw std::bad_alloc or allocate gigabytes), so loadCloud() uses the
/// bounds-checked readers of cloud_reader.h, which give PCL's layout on valid files. PCL 1.13's
/// savePLYFile(PolygonMesh) silently drops every field it does not know (intensity, confidence,
/// ...), and its saveVTKFile / saveOBJFile report success even when the file cannot be opened.

#include "cloud_reader.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/Vertices.h>

#include <Eigen/Core>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace pcl_ipd_cli {

enum class FileFormat { Unknown, PCD, PLY, OBJ, VTK };

/// \brief Format from the (case-insensitive) file extension.
FileFormat formatFromPath(const std::string& path);
const char* formatName(FileFormat format);

/// \brief What loadCloud() found besides the points.
struct LoadInfo {
  FileFormat format = FileFormat::Unknown;
  std::size_t faces = 0; ///< faces of a PLY mesh, which are read and discarded
  Viewpoint viewpoint;   ///< a PCD file's VIEWPOINT (given = false for PLY or none)
};

/// \brief Reads a PCD or PLY file (a PLY mesh is read for its vertices) with all its fields.
/// \param[in] cancel if non-null and set (e.g. by a SIGINT handler), reading stops early.
/// \return an empty string on success, else a one-line message saying what went wrong.
std::string loadCloud(const std::string& path, pcl::PCLPointCloud2& cloud, LoadInfo* info = nullptr,
                      const std::atomic<bool>* cancel = nullptr);

/// \brief Indices into cloud.fields of the coordinates and normals, -1 when absent.
struct FieldLayout {
  int x = -1, y = -1, z = -1;
  int nx = -1, ny = -1, nz = -1; ///< normal_x/y/z, or PLY's nx/ny/nz
  int vx = -1, vy = -1, vz = -1; ///< vp_x/y/z: where the sensor that saw the point stood
  bool hasXYZ() const { return x >= 0 && y >= 0 && z >= 0; }
  bool hasNormals() const { return nx >= 0 && ny >= 0 && nz >= 0; }
  bool hasViewpoints() const { return vx >= 0 && vy >= 0 && vz >= 0; }
};
FieldLayout findFields(const pcl::PCLPointCloud2& cloud);

/// \brief Space-separated field names, for error messages.
std::string fieldNames(const pcl::PCLPointCloud2& cloud);

/// \brief Copies positions (and normals) out of any numeric field type; keeps width and height
/// so that indices into the result are indices into cloud. Requires layout.hasXYZ().
void toPointCloud(const pcl::PCLPointCloud2& cloud, const FieldLayout& layout,
                  pcl::PointCloud<pcl::PointXYZ>& out);
/// \brief As above; requires layout.hasNormals() as well.
void toPointCloud(const pcl::PCLPointCloud2& cloud, const FieldLayout& layout,
                  pcl::PointCloud<pcl::PointNormal>& out);

/// \brief Positions (and, if asked and present, normals) in double precision, exactly as the
/// file holds them: what pcl_ipd_reconstruct meshes and writes back. Requires layout.hasXYZ().
void toPoints(const pcl::PCLPointCloud2& cloud, const FieldLayout& layout,
              std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>* normals);

/// \brief Each point's viewpoint (vp_x, vp_y, vp_z) in double precision. Requires
/// layout.hasViewpoints().
void toViewpoints(const pcl::PCLPointCloud2& cloud, const FieldLayout& layout,
                  std::vector<Eigen::Vector3d>& viewpoints);

/// \brief Whether a coordinate field holds values a float cannot (doubles, 32/64-bit integers).
bool hasDoubleCoordinates(const pcl::PCLPointCloud2& cloud, const FieldLayout& layout);

template <typename PointT> std::size_t countFinite(const pcl::PointCloud<PointT>& cloud) {
  std::size_t n = 0;
  for (const auto& p : cloud.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) ++n;
  return n;
}

/// \brief Reads a rigid pose: 16 numbers, a 4x4 matrix row by row (as KITTI or fast_gicp
/// write them), whose last row is 0 0 0 1. \return "" or what is wrong with the file.
std::string readPose(const std::string& path, Eigen::Matrix4d& pose);

/// \brief Applies `pose` to the coordinates (and normals, viewpoints) of every point, in place.
/// Only float and double coordinates can be moved. \return "" or why not.
std::string transformCloud(pcl::PCLPointCloud2& cloud, const FieldLayout& layout,
                           const Eigen::Matrix4d& pose);

/// \brief Appends the points of `more` to `cloud` as one unorganized cloud; both must have the
/// same fields (names, types, counts, offsets). \return "" or why not.
std::string appendCloud(pcl::PCLPointCloud2& cloud, const pcl::PCLPointCloud2& more);

struct WriteOptions {
  bool binary = true; ///< PLY only: OBJ is always text, VTK always binary (NaN-safe)
};

/// \brief Writes cloud (every point, every field the format can hold) with polygons whose
/// indices refer to it.
/// \param[out] dropped names of fields the format could not store (OBJ keeps no scalars).
/// \return an empty string on success, else a message saying what went wrong.
std::string saveMesh(const std::string& path, FileFormat format, const pcl::PCLPointCloud2& cloud,
                     const std::vector<pcl::Vertices>& polygons, const WriteOptions& options,
                     std::vector<std::string>* dropped = nullptr);

} // namespace pcl_ipd_cli
