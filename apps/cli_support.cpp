#include "cli_support.h"

#include "cloud_reader.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>

namespace pcl_ipd_cli {
namespace {

using Field = pcl::PCLPointField;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

template <typename T> T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T)); // cloud data carries no alignment guarantee
  return v;
}

double readValue(const std::uint8_t* p, std::uint8_t type) {
  switch (type) {
  case Field::BOOL:
  case Field::UINT8:
    return load<std::uint8_t>(p);
  case Field::INT8:
    return load<std::int8_t>(p);
  case Field::INT16:
    return load<std::int16_t>(p);
  case Field::UINT16:
    return load<std::uint16_t>(p);
  case Field::INT32:
    return load<std::int32_t>(p);
  case Field::UINT32:
    return load<std::uint32_t>(p);
  case Field::INT64:
    return static_cast<double>(load<std::int64_t>(p));
  case Field::UINT64:
    return static_cast<double>(load<std::uint64_t>(p));
  case Field::FLOAT32:
    return load<float>(p);
  case Field::FLOAT64:
    return load<double>(p);
  default:
    return std::numeric_limits<double>::quiet_NaN();
  }
}

std::size_t pointCount(const pcl::PCLPointCloud2& cloud) {
  return static_cast<std::size_t>(cloud.width) * cloud.height;
}

/// Hand-made clouds often leave row_step at 0; rows are then packed.
std::size_t rowStep(const pcl::PCLPointCloud2& cloud) {
  return cloud.row_step ? cloud.row_step : static_cast<std::size_t>(cloud.point_step) * cloud.width;
}

/// Organized clouds may pad their rows, so points are addressed through row_step.
const std::uint8_t* pointData(const pcl::PCLPointCloud2& cloud, std::size_t i) {
  const std::size_t row = cloud.width ? i / cloud.width : 0;
  const std::size_t col = cloud.width ? i % cloud.width : 0;
  return cloud.data.data() + row * rowStep(cloud) + col * cloud.point_step;
}

/// Every field access below trusts offsets and sizes, so check them once up front.
std::string checkLayout(const pcl::PCLPointCloud2& cloud) {
  const std::size_t n = pointCount(cloud);
  if (n == 0) return {};
  const std::size_t row_step = rowStep(cloud);
  if (static_cast<std::size_t>(cloud.point_step) * cloud.width > row_step ||
      cloud.data.size() < row_step * cloud.height)
    return "point cloud data is smaller than its width, height and point step claim";
  for (const auto& f : cloud.fields) {
    const std::size_t size = reader_detail::datatypeSize(f.datatype);
    if (size == 0) return "field '" + f.name + "' has an unknown data type";
    if (f.offset + size * std::max<std::uint32_t>(f.count, 1) > cloud.point_step)
      return "field '" + f.name + "' reaches past the end of the point";
  }
  return {};
}

bool isPadding(const Field& f) {
  return f.name.empty() || f.name == "_";
}
bool isColour(const Field& f) {
  return (f.name == "rgb" || f.name == "rgba") &&
         (f.datatype == Field::FLOAT32 || f.datatype == Field::UINT32);
}
std::uint32_t colourAt(const std::uint8_t* point, const Field& f) {
  return load<std::uint32_t>(point + f.offset); // 0xAARRGGBB whatever the declared type
}
std::uint32_t fieldCount(const Field& f) {
  return std::max<std::uint32_t>(f.count, 1);
}

template <typename PointT>
void copyXYZ(const pcl::PCLPointCloud2& cloud, const FieldLayout& layout,
             pcl::PointCloud<PointT>& out) {
  const auto& f = cloud.fields;
  out.resize(pointCount(cloud));
  out.width = cloud.width;
  out.height = cloud.height;
  out.is_dense = false; // the engine filters non-finite points itself
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::uint8_t* p = pointData(cloud, i);
    auto& q = out[i];
    q.x = static_cast<float>(readValue(p + f[layout.x].offset, f[layout.x].datatype));
    q.y = static_cast<float>(readValue(p + f[layout.y].offset, f[layout.y].datatype));
    q.z = static_cast<float>(readValue(p + f[layout.z].offset, f[layout.z].datatype));
  }
}

// --- text formatting --------------------------------------------------------------------------

void appendValue(std::string& s, const std::uint8_t* p, std::uint8_t type) {
  char buf[40];
  int n = 0;
  switch (type) {
  case Field::FLOAT32:
    // max_digits10 digits so that text output round-trips exactly
    n = std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(load<float>(p)));
    break;
  case Field::FLOAT64:
    n = std::snprintf(buf, sizeof buf, "%.17g", load<double>(p));
    break;
  case Field::INT64:
    n = std::snprintf(buf, sizeof buf, "%" PRId64, load<std::int64_t>(p));
    break;
  case Field::UINT64:
    n = std::snprintf(buf, sizeof buf, "%" PRIu64, load<std::uint64_t>(p));
    break;
  case Field::UINT32:
    n = std::snprintf(buf, sizeof buf, "%" PRIu32, load<std::uint32_t>(p));
    break;
  default:
    n = std::snprintf(buf, sizeof buf, "%.0f", readValue(p, type));
    break;
  }
  s.append(buf, static_cast<std::size_t>(std::max(n, 0)));
}

void appendDouble(std::string& s, double v, bool single) {
  char buf[40];
  const int n = std::snprintf(buf, sizeof buf, single ? "%.9g" : "%.17g", v);
  s.append(buf, static_cast<std::size_t>(std::max(n, 0)));
}

void appendInt(std::string& s, long long v) {
  char buf[24];
  const int n = std::snprintf(buf, sizeof buf, "%lld", v);
  s.append(buf, static_cast<std::size_t>(std::max(n, 0)));
}

/// Buffers output and flushes it in large chunks; remembers the first failure.
class Sink {
public:
  explicit Sink(const std::string& path) : out_(path, std::ios::binary | std::ios::trunc) {
    if (!out_) error_ = std::strerror(errno);
  }
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  std::string& buffer() { return buf_; }
  void maybeFlush() {
    if (buf_.size() >= (1u << 20)) flush();
  }
  bool finish() {
    flush();
    if (ok()) {
      out_.close();
      if (!out_) error_ = "write failed";
    }
    return ok();
  }

private:
  void flush() {
    if (!ok() || buf_.empty()) return;
    out_.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
    if (!out_) error_ = errno ? std::strerror(errno) : "write failed";
    buf_.clear();
  }
  std::ofstream out_;
  std::string buf_;
  std::string error_;
};

std::string openError(const std::string& path, const Sink& sink) {
  return "cannot write '" + path + "': " + sink.error();
}

// --- PLY ---------------------------------------------------------------------------------------

const char* plyType(std::uint8_t type) {
  switch (type) {
  case Field::INT8:
    return "char";
  case Field::BOOL:
  case Field::UINT8:
    return "uchar";
  case Field::INT16:
    return "short";
  case Field::UINT16:
    return "ushort";
  case Field::INT32:
    return "int";
  case Field::UINT32:
    return "uint";
  case Field::FLOAT32:
    return "float";
  default:
    return "double"; // PLY has no 64-bit integers
  }
}

std::string plyName(const std::string& name) {
  // The names MeshLab, CloudCompare and PCL's own mesh writer use.
  if (name == "normal_x") return "nx";
  if (name == "normal_y") return "ny";
  if (name == "normal_z") return "nz";
  return name;
}

bool hostIsLittleEndian() {
  const std::uint16_t one = 1;
  std::uint8_t first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

void appendBinary(std::string& s, const std::uint8_t* p, std::uint8_t type) {
  if (type == Field::INT64 || type == Field::UINT64) {
    const double v = readValue(p, type);
    s.append(reinterpret_cast<const char*>(&v), sizeof v);
  } else {
    s.append(reinterpret_cast<const char*>(p), reader_detail::datatypeSize(type));
  }
}

std::string savePLY(const std::string& path, const pcl::PCLPointCloud2& cloud,
                    const std::vector<pcl::Vertices>& polygons, bool binary) {
  for (const auto& poly : polygons)
    if (poly.vertices.size() > 255) return "polygon with more than 255 vertices";

  Sink sink(path);
  if (!sink.ok()) return openError(path, sink);
  std::string& s = sink.buffer();
  const std::size_t n = pointCount(cloud);

  s += "ply\nformat ";
  s += binary ? (hostIsLittleEndian() ? "binary_little_endian" : "binary_big_endian") : "ascii";
  s += " 1.0\ncomment generated by pcl_ipd\nelement vertex ";
  appendInt(s, static_cast<long long>(n));
  s += '\n';
  for (const auto& f : cloud.fields) {
    if (isPadding(f)) continue;
    if (isColour(f)) {
      s += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
      if (f.name == "rgba") s += "property uchar alpha\n";
    } else if (fieldCount(f) > 1) {
      s += "property list uchar ";
      s += plyType(f.datatype);
      s += ' ' + plyName(f.name) + '\n';
    } else {
      s += "property ";
      s += plyType(f.datatype);
      s += ' ' + plyName(f.name) + '\n';
    }
  }
  s += "element face ";
  appendInt(s, static_cast<long long>(polygons.size()));
  s += "\nproperty list uchar int vertex_indices\nend_header\n";

  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = pointData(cloud, i);
    bool first = true;
    auto sep = [&] {
      if (!binary && !first) s += ' ';
      first = false;
    };
    for (const auto& f : cloud.fields) {
      if (isPadding(f)) continue;
      if (isColour(f)) {
        const std::uint32_t c = colourAt(p, f);
        const std::uint8_t rgba[4] = {
            static_cast<std::uint8_t>(c >> 16), static_cast<std::uint8_t>(c >> 8),
            static_cast<std::uint8_t>(c), static_cast<std::uint8_t>(c >> 24)};
        const int channels = f.name == "rgba" ? 4 : 3;
        for (int k = 0; k < channels; ++k) {
          sep();
          if (binary)
            s += static_cast<char>(rgba[k]);
          else
            appendInt(s, rgba[k]);
        }
        continue;
      }
      const std::uint32_t count = fieldCount(f);
      const std::size_t size = reader_detail::datatypeSize(f.datatype);
      if (count > 1) {
        sep();
        if (binary)
          s += static_cast<char>(std::min<std::uint32_t>(count, 255));
        else
          appendInt(s, std::min<std::uint32_t>(count, 255));
      }
      for (std::uint32_t c = 0; c < std::min<std::uint32_t>(count, 255); ++c) {
        sep();
        if (binary)
          appendBinary(s, p + f.offset + c * size, f.datatype);
        else
          appendValue(s, p + f.offset + c * size, f.datatype);
      }
    }
    if (!binary) s += '\n';
    sink.maybeFlush();
  }

  for (const auto& poly : polygons) {
    if (binary) {
      s += static_cast<char>(poly.vertices.size());
      for (const auto v : poly.vertices) {
        const std::int32_t idx = static_cast<std::int32_t>(v);
        s.append(reinterpret_cast<const char*>(&idx), sizeof idx);
      }
    } else {
      appendInt(s, static_cast<long long>(poly.vertices.size()));
      for (const auto v : poly.vertices) {
        s += ' ';
        appendInt(s, static_cast<long long>(v));
      }
      s += '\n';
    }
    sink.maybeFlush();
  }
  if (!sink.finish()) return openError(path, sink);
  return {};
}

// --- VTK (legacy, binary) ---------------------------------------------------------------------
// Binary because VTK's ASCII reader cannot parse "nan", and the cloud keeps its non-finite
// points so that polygon indices stay valid. Legacy binary data is big-endian.

const char* vtkType(std::uint8_t type) {
  switch (type) {
  case Field::INT8:
    return "char";
  case Field::BOOL:
  case Field::UINT8:
    return "unsigned_char";
  case Field::INT16:
    return "short";
  case Field::UINT16:
    return "unsigned_short";
  case Field::INT32:
    return "int";
  case Field::UINT32:
    return "unsigned_int";
  case Field::INT64:
    return "vtktypeint64";
  case Field::UINT64:
    return "vtktypeuint64";
  case Field::FLOAT32:
    return "float";
  default:
    return "double";
  }
}

void appendBigEndian(std::string& s, const void* value, std::size_t size) {
  const auto* bytes = static_cast<const char*>(value);
  if (hostIsLittleEndian())
    for (std::size_t k = size; k-- > 0;) s += bytes[k];
  else
    s.append(bytes, size);
}

template <typename T> void appendBigEndian(std::string& s, T value) {
  appendBigEndian(s, &value, sizeof value);
}

std::string saveVTK(const std::string& path, const pcl::PCLPointCloud2& cloud,
                    const FieldLayout& layout, const std::vector<pcl::Vertices>& polygons) {
  Sink sink(path);
  if (!sink.ok()) return openError(path, sink);
  std::string& s = sink.buffer();
  const auto& fields = cloud.fields;
  const std::size_t n = pointCount(cloud);

  auto isFloat = [&](int f) { return fields[f].datatype == Field::FLOAT32; };
  const bool single = isFloat(layout.x) && isFloat(layout.y) && isFloat(layout.z);
  s += "# vtk DataFile Version 3.0\npcl_ipd mesh\nBINARY\nDATASET POLYDATA\nPOINTS ";
  appendInt(s, static_cast<long long>(n));
  s += single ? " float\n" : " double\n";
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = pointData(cloud, i);
    for (const int f : {layout.x, layout.y, layout.z}) {
      const double v = readValue(p + fields[f].offset, fields[f].datatype);
      if (single)
        appendBigEndian(s, static_cast<float>(v));
      else
        appendBigEndian(s, v);
    }
    sink.maybeFlush();
  }

  std::size_t entries = 0;
  for (const auto& poly : polygons) entries += poly.vertices.size() + 1;
  s += "\nPOLYGONS ";
  appendInt(s, static_cast<long long>(polygons.size()));
  s += ' ';
  appendInt(s, static_cast<long long>(entries));
  s += '\n';
  for (const auto& poly : polygons) {
    appendBigEndian(s, static_cast<std::int32_t>(poly.vertices.size()));
    for (const auto v : poly.vertices) appendBigEndian(s, static_cast<std::int32_t>(v));
    sink.maybeFlush();
  }
  s += '\n';

  // Everything but the coordinates becomes point data, so no field is lost.
  std::vector<int> others;
  int colour = -1;
  for (int f = 0; f < static_cast<int>(fields.size()); ++f) {
    if (f == layout.x || f == layout.y || f == layout.z || isPadding(fields[f])) continue;
    if (layout.hasNormals() && (f == layout.nx || f == layout.ny || f == layout.nz)) continue;
    if (isColour(fields[f]) && colour < 0)
      colour = f;
    else
      others.push_back(f);
  }
  if (n == 0 || (!layout.hasNormals() && colour < 0 && others.empty())) {
    if (!sink.finish()) return openError(path, sink);
    return {};
  }
  s += "POINT_DATA ";
  appendInt(s, static_cast<long long>(n));
  s += '\n';
  if (layout.hasNormals()) {
    s += "NORMALS normals float\n";
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t* p = pointData(cloud, i);
      for (const int f : {layout.nx, layout.ny, layout.nz})
        appendBigEndian(s, static_cast<float>(readValue(p + fields[f].offset, fields[f].datatype)));
      sink.maybeFlush();
    }
    s += '\n';
  }
  if (colour >= 0) {
    // Binary colour scalars are unsigned chars, so colours survive exactly.
    const bool alpha = fields[colour].name == "rgba";
    s += alpha ? "COLOR_SCALARS rgba 4\n" : "COLOR_SCALARS rgb 3\n";
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t c = colourAt(pointData(cloud, i), fields[colour]);
      s += static_cast<char>(c >> 16);
      s += static_cast<char>(c >> 8);
      s += static_cast<char>(c);
      if (alpha) s += static_cast<char>(c >> 24);
      sink.maybeFlush();
    }
    s += '\n';
  }
  if (!others.empty()) {
    s += "FIELD FieldData ";
    appendInt(s, static_cast<long long>(others.size()));
    s += '\n';
    for (const int f : others) {
      const Field& field = fields[f];
      const std::uint32_t count = fieldCount(field);
      const std::size_t size = reader_detail::datatypeSize(field.datatype);
      s += field.name + ' ';
      appendInt(s, count);
      s += ' ';
      appendInt(s, static_cast<long long>(n));
      s += ' ';
      s += vtkType(field.datatype);
      s += '\n';
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint8_t* p = pointData(cloud, i) + field.offset;
        for (std::uint32_t c = 0; c < count; ++c) appendBigEndian(s, p + c * size, size);
        sink.maybeFlush();
      }
      s += '\n';
    }
  }
  if (!sink.finish()) return openError(path, sink);
  return {};
}

// --- OBJ ----------------------------------------------------------------------------------------

std::string saveOBJ(const std::string& path, const pcl::PCLPointCloud2& cloud,
                    const FieldLayout& layout, const std::vector<pcl::Vertices>& polygons,
                    std::vector<std::string>* dropped) {
  const auto& fields = cloud.fields;
  int colour = -1;
  for (int f = 0; f < static_cast<int>(fields.size()); ++f) {
    if (f == layout.x || f == layout.y || f == layout.z || isPadding(fields[f])) continue;
    if (layout.hasNormals() && (f == layout.nx || f == layout.ny || f == layout.nz)) continue;
    if (isColour(fields[f]) && colour < 0) {
      colour = f;
      if (dropped && fields[f].name == "rgba") dropped->push_back("alpha");
    } else if (dropped) {
      dropped->push_back(fields[f].name);
    }
  }

  Sink sink(path);
  if (!sink.ok()) return openError(path, sink);
  std::string& s = sink.buffer();
  const std::size_t n = pointCount(cloud);
  s += "# generated by pcl_ipd: ";
  appendInt(s, static_cast<long long>(n));
  s += " vertices, ";
  appendInt(s, static_cast<long long>(polygons.size()));
  s += " faces\n";
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = pointData(cloud, i);
    s += 'v';
    for (const int f : {layout.x, layout.y, layout.z}) {
      s += ' ';
      // Short form for floats only: integer and double coordinates keep every digit.
      appendDouble(s, readValue(p + fields[f].offset, fields[f].datatype),
                   fields[f].datatype == Field::FLOAT32);
    }
    if (colour >= 0) {
      // "v x y z r g b" with colours in [0, 1]: the extension MeshLab and Blender read.
      const std::uint32_t c = colourAt(p, fields[colour]);
      for (const int shift : {16, 8, 0}) {
        s += ' ';
        appendDouble(s, ((c >> shift) & 0xffu) / 255.0, true);
      }
    }
    s += '\n';
    if (layout.hasNormals()) {
      s += "vn";
      for (const int f : {layout.nx, layout.ny, layout.nz}) {
        s += ' ';
        appendDouble(s, readValue(p + fields[f].offset, fields[f].datatype), true);
      }
      s += '\n';
    }
    sink.maybeFlush();
  }
  for (const auto& poly : polygons) {
    s += 'f';
    for (const auto v : poly.vertices) {
      const long long one_based = static_cast<long long>(v) + 1;
      s += ' ';
      appendInt(s, one_based);
      if (layout.hasNormals()) {
        s += "//";
        appendInt(s, one_based);
      }
    }
    s += '\n';
    sink.maybeFlush();
  }
  if (!sink.finish()) return openError(path, sink);
  return {};
}

} // namespace

FileFormat formatFromPath(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
    return FileFormat::Unknown;
  const std::string ext = lower(path.substr(dot + 1));
  if (ext == "pcd") return FileFormat::PCD;
  if (ext == "ply") return FileFormat::PLY;
  if (ext == "obj") return FileFormat::OBJ;
  if (ext == "vtk") return FileFormat::VTK;
  return FileFormat::Unknown;
}

const char* formatName(FileFormat format) {
  switch (format) {
  case FileFormat::PCD:
    return "PCD";
  case FileFormat::PLY:
    return "PLY";
  case FileFormat::OBJ:
    return "OBJ";
  case FileFormat::VTK:
    return "VTK";
  default:
    return "unknown";
  }
}

std::string loadCloud(const std::string& path, pcl::PCLPointCloud2& cloud, LoadInfo* info,
                      const std::atomic<bool>* cancel) {
  const FileFormat format = formatFromPath(path);
  if (info) *info = LoadInfo{format, 0, {}};
  if (format != FileFormat::PCD && format != FileFormat::PLY)
    return "'" + path + "': unsupported input format (expected .pcd or .ply)";
  std::size_t faces = 0;
  const std::string problem = format == FileFormat::PCD
                                  ? readPCD(path, cloud, cancel, info ? &info->viewpoint : nullptr)
                                  : readPLY(path, cloud, &faces, cancel);
  if (!problem.empty()) return problem;
  if (info) info->faces = faces;
  const std::string layout_error = checkLayout(cloud);
  if (!layout_error.empty()) return "'" + path + "': " + layout_error;
  return {};
}

FieldLayout findFields(const pcl::PCLPointCloud2& cloud) {
  FieldLayout l;
  for (int i = 0; i < static_cast<int>(cloud.fields.size()); ++i) {
    const std::string& name = cloud.fields[i].name;
    int* slot = nullptr;
    if (name == "x")
      slot = &l.x;
    else if (name == "y")
      slot = &l.y;
    else if (name == "z")
      slot = &l.z;
    else if (name == "normal_x" || name == "nx")
      slot = &l.nx;
    else if (name == "normal_y" || name == "ny")
      slot = &l.ny;
    else if (name == "normal_z" || name == "nz")
      slot = &l.nz;
    else if (name == "vp_x")
      slot = &l.vx;
    else if (name == "vp_y")
      slot = &l.vy;
    else if (name == "vp_z")
      slot = &l.vz;
    if (slot && *slot < 0) *slot = i;
  }
  return l;
}

std::string fieldNames(const pcl::PCLPointCloud2& cloud) {
  std::string names;
  for (const auto& f : cloud.fields) {
    if (isPadding(f)) continue;
    if (!names.empty()) names += ' ';
    names += f.name;
  }
  return names.empty() ? "(none)" : names;
}

void toPointCloud(const pcl::PCLPointCloud2& cloud, const FieldLayout& layout,
                  pcl::PointCloud<pcl::PointXYZ>& out) {
  copyXYZ(cloud, layout, out);
}

void toPointCloud(const pcl::PCLPointCloud2& cloud, const FieldLayout& layout,
                  pcl::PointCloud<pcl::PointNormal>& out) {
  copyXYZ(cloud, layout, out);
  const auto& f = cloud.fields;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::uint8_t* p = pointData(cloud, i);
    auto& q = out[i];
    q.normal_x = static_cast<float>(readValue(p + f[layout.nx].offset, f[layout.nx].datatype));
    q.normal_y = static_cast<float>(readValue(p + f[layout.ny].offset, f[layout.ny].datatype));
    q.normal_z = static_cast<float>(readValue(p + f[layout.nz].offset, f[layout.nz].datatype));
    q.curvature = 0.0f;
  }
}

namespace {

/// Fields x, y, z (indices into `fields`) of the point at p, as doubles.
Eigen::Vector3d readVector(const std::vector<pcl::PCLPointField>& f, const std::uint8_t* p, int x,
                           int y, int z) {
  return Eigen::Vector3d(readValue(p + f[x].offset, f[x].datatype),
                         readValue(p + f[y].offset, f[y].datatype),
                         readValue(p + f[z].offset, f[z].datatype));
}

} // namespace

void toPoints(const pcl::PCLPointCloud2& cloud, const FieldLayout& layout,
              std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>* normals) {
  const auto& f = cloud.fields;
  const std::size_t n = pointCount(cloud);
  points.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    points[i] = readVector(f, pointData(cloud, i), layout.x, layout.y, layout.z);
  if (!normals) return;
  normals->clear();
  if (!layout.hasNormals()) return;
  normals->resize(n);
  for (std::size_t i = 0; i < n; ++i)
    (*normals)[i] = readVector(f, pointData(cloud, i), layout.nx, layout.ny, layout.nz);
}

void toViewpoints(const pcl::PCLPointCloud2& cloud, const FieldLayout& layout,
                  std::vector<Eigen::Vector3d>& viewpoints) {
  const std::size_t n = pointCount(cloud);
  viewpoints.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    viewpoints[i] = readVector(cloud.fields, pointData(cloud, i), layout.vx, layout.vy, layout.vz);
}

bool hasDoubleCoordinates(const pcl::PCLPointCloud2& cloud, const FieldLayout& layout) {
  for (const int i : {layout.x, layout.y, layout.z}) {
    const auto t = cloud.fields[i].datatype;
    if (t == Field::FLOAT64 || t == Field::INT32 || t == Field::UINT32 || t == Field::INT64 ||
        t == Field::UINT64)
      return true;
  }
  return false;
}

std::string readPose(const std::string& path, Eigen::Matrix4d& pose) {
  std::ifstream in(path);
  if (!in) return "cannot read the pose file '" + path + "': " + std::strerror(errno);
  std::vector<double> values;
  for (std::string word; in >> word && values.size() <= 16;) {
    char* end = nullptr;
    const double v = std::strtod(word.c_str(), &end);
    if (*end != '\0' || !std::isfinite(v))
      return "the pose file '" + path + "' holds '" + word + "', not a number";
    values.push_back(v);
  }
  if (values.size() != 16)
    return "the pose file '" + path + "' must hold 16 numbers (a 4x4 matrix), not " +
           (values.size() > 16 ? std::string("more") : std::to_string(values.size()));
  for (int i = 0; i < 16; ++i) pose(i / 4, i % 4) = values[i];
  if (!pose.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)))
    return "the pose in '" + path + "' is not rigid: its last row must be 0 0 0 1";
  return {};
}

namespace {

template <typename T> void store(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

} // namespace

std::string transformCloud(pcl::PCLPointCloud2& cloud, const FieldLayout& layout,
                           const Eigen::Matrix4d& pose) {
  const auto& f = cloud.fields;
  const auto movable = [&](int i) {
    return f[i].datatype == Field::FLOAT32 || f[i].datatype == Field::FLOAT64;
  };
  for (const int i : {layout.x, layout.y, layout.z})
    if (!movable(i)) return "coordinate field '" + f[i].name + "' is not float or double";
  const bool normals =
      layout.hasNormals() && movable(layout.nx) && movable(layout.ny) && movable(layout.nz);
  const bool viewpoints =
      layout.hasViewpoints() && movable(layout.vx) && movable(layout.vy) && movable(layout.vz);
  const auto write = [&](std::uint8_t* p, int i, double v) {
    if (f[i].datatype == Field::FLOAT32)
      store(p + f[i].offset, static_cast<float>(v));
    else
      store(p + f[i].offset, v);
  };
  const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = pose.topRightCorner<3, 1>();
  for (std::size_t k = 0; k < pointCount(cloud); ++k) {
    auto* p = const_cast<std::uint8_t*>(pointData(cloud, k));
    const Eigen::Vector3d q = r * readVector(f, p, layout.x, layout.y, layout.z) + t;
    write(p, layout.x, q.x());
    write(p, layout.y, q.y());
    write(p, layout.z, q.z());
    if (viewpoints) { // sensor positions move with the points
      const Eigen::Vector3d v = r * readVector(f, p, layout.vx, layout.vy, layout.vz) + t;
      write(p, layout.vx, v.x());
      write(p, layout.vy, v.y());
      write(p, layout.vz, v.z());
    }
    if (!normals) continue;
    const Eigen::Vector3d n = r * readVector(f, p, layout.nx, layout.ny, layout.nz);
    write(p, layout.nx, n.x());
    write(p, layout.ny, n.y());
    write(p, layout.nz, n.z());
  }
  return {};
}

std::string appendCloud(pcl::PCLPointCloud2& cloud, const pcl::PCLPointCloud2& more) {
  const auto same = [](const pcl::PCLPointField& a, const pcl::PCLPointField& b) {
    return a.name == b.name && a.datatype == b.datatype && a.count == b.count &&
           a.offset == b.offset;
  };
  if (cloud.fields.size() != more.fields.size() || cloud.point_step != more.point_step ||
      !std::equal(cloud.fields.begin(), cloud.fields.end(), more.fields.begin(), same))
    return "the fields differ (" + fieldNames(cloud) + " against " + fieldNames(more) + ")";
  if (const std::string bad = checkLayout(more); !bad.empty()) return bad;
  std::vector<std::uint8_t> data;
  data.reserve((pointCount(cloud) + pointCount(more)) * cloud.point_step);
  for (const pcl::PCLPointCloud2* c : {static_cast<const pcl::PCLPointCloud2*>(&cloud), &more})
    for (std::size_t k = 0; k < pointCount(*c); ++k) {
      const std::uint8_t* p = pointData(*c, k);
      data.insert(data.end(), p, p + c->point_step);
    }
  cloud.width = static_cast<std::uint32_t>(pointCount(cloud) + pointCount(more));
  cloud.height = 1;
  cloud.row_step = cloud.width * cloud.point_step;
  cloud.is_dense = cloud.is_dense && more.is_dense;
  cloud.data = std::move(data);
  return {};
}

std::string saveMesh(const std::string& path, FileFormat format, const pcl::PCLPointCloud2& cloud,
                     const std::vector<pcl::Vertices>& polygons, const WriteOptions& options,
                     std::vector<std::string>* dropped) {
  if (dropped) dropped->clear();
  const std::string layout_error = checkLayout(cloud);
  if (!layout_error.empty()) return layout_error;
  const FieldLayout layout = findFields(cloud);
  if (!layout.hasXYZ()) return "the cloud has no x, y and z fields";
  const std::size_t n = pointCount(cloud);
  for (const auto& poly : polygons)
    for (const auto v : poly.vertices)
      if (static_cast<std::size_t>(v) >= n) return "a polygon refers to a point past the cloud";

  switch (format) {
  case FileFormat::PLY:
    return savePLY(path, cloud, polygons, options.binary);
  case FileFormat::VTK:
    return saveVTK(path, cloud, layout, polygons);
  case FileFormat::OBJ:
    return saveOBJ(path, cloud, layout, polygons, dropped);
  default:
    return "'" + path + "': unsupported output format (expected .ply, .obj or .vtk)";
  }
}

} // namespace pcl_ipd_cli
