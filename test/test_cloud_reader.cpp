// Our PCD/PLY readers: identical to PCL's on valid files, one-line errors (never a crash, hang,
// abort or huge allocation) on broken and hostile ones.
#include <cloud_reader.h>

#include <gtest/gtest.h>
#include <pcl/conversions.h>
#include <pcl/io/lzf.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>
#include <pcl/PolygonMesh.h>

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace pcl_ipd_cli {
namespace {

namespace fs = std::filesystem;
using Field = pcl::PCLPointField;

const std::string kData = PCL_IPD_TEST_DATA_DIR;
const std::string kDemo = PCL_IPD_DEMO_DATA_DIR;

class CloudReader : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "pcl_ipd_reader_" + std::to_string(::getpid()) + "/";
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::string write(const std::string& name, const std::string& bytes) const {
    const std::string path = dir_ + name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
  }
  std::string path(const std::string& name) const { return dir_ + name; }

  std::string dir_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool isPLY(const std::string& path) {
  return fs::path(path).extension() == ".ply";
}

std::string readAny(const std::string& path, pcl::PCLPointCloud2& cloud,
                    std::size_t* faces = nullptr, const std::atomic<bool>* cancel = nullptr) {
  if (isPLY(path)) return readPLY(path, cloud, faces, cancel);
  return readPCD(path, cloud, cancel);
}

/// A failure is one line that names the file, and leaves an empty cloud.
void expectError(const std::string& path, const std::string& contains = "") {
  pcl::PCLPointCloud2 cloud;
  std::size_t faces = 7;
  const std::string message = readAny(path, cloud, &faces);
  ASSERT_FALSE(message.empty()) << path << " was accepted";
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_NE(message.find(contains), std::string::npos)
      << "'" << message << "' lacks '" << contains << "'";
  EXPECT_TRUE(cloud.data.empty());
  EXPECT_EQ(cloud.width, 0u);
  if (isPLY(path)) {
    EXPECT_EQ(faces, 0u);
  }
}

void expectSameCloud(const pcl::PCLPointCloud2& ours, const pcl::PCLPointCloud2& pcl) {
  ASSERT_EQ(ours.fields.size(), pcl.fields.size());
  for (std::size_t i = 0; i < pcl.fields.size(); ++i) {
    SCOPED_TRACE("field " + pcl.fields[i].name);
    EXPECT_EQ(ours.fields[i].name, pcl.fields[i].name);
    EXPECT_EQ(ours.fields[i].offset, pcl.fields[i].offset);
    EXPECT_EQ(ours.fields[i].datatype, pcl.fields[i].datatype);
    EXPECT_EQ(ours.fields[i].count, pcl.fields[i].count);
  }
  EXPECT_EQ(ours.width, pcl.width);
  EXPECT_EQ(ours.height, pcl.height);
  EXPECT_EQ(ours.point_step, pcl.point_step);
  EXPECT_EQ(ours.row_step, pcl.row_step);
  EXPECT_EQ(ours.is_bigendian, pcl.is_bigendian);
  ASSERT_EQ(ours.data.size(), pcl.data.size());
  EXPECT_TRUE(ours.data == pcl.data) << "data bytes differ";
}

/// Reads path with our reader and with PCL's and compares everything.
void expectSameAsPCL(const std::string& path) {
  SCOPED_TRACE(path);
  pcl::PCLPointCloud2 ours, theirs;
  std::size_t faces = 0;
  const std::string message = readAny(path, ours, &faces);
  ASSERT_EQ(message, "");
  if (isPLY(path)) {
    pcl::PolygonMesh mesh;
    ASSERT_EQ(pcl::io::loadPLYFile(path, mesh), 0);
    theirs = mesh.cloud;
    EXPECT_EQ(faces, mesh.polygons.size());
  } else {
    ASSERT_EQ(pcl::io::loadPCDFile(path, theirs), 0);
  }
  expectSameCloud(ours, theirs);
  EXPECT_GT(ours.data.size(), 0u);
}

template <typename T>
T valueAt(const pcl::PCLPointCloud2& c, std::size_t point, std::size_t field) {
  T v;
  std::memcpy(&v, c.data.data() + point * c.point_step + c.fields.at(field).offset, sizeof v);
  return v;
}

std::string pcdHeader(const std::string& fields, const std::string& size, const std::string& type,
                      const std::string& count, const std::string& width, const std::string& height,
                      const std::string& points, const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " +
         size + "\nTYPE " + type + "\nCOUNT " + count + "\nWIDTH " + width + "\nHEIGHT " + height +
         "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points + "\nDATA " + data + "\n";
}

std::string xyzHeader(const std::string& points, const std::string& data) {
  return pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", points, "1", points, data);
}

template <typename T> void appendLE(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v); // the test hosts are little-endian
}
template <typename T> void appendBE(std::string& s, T v) {
  char b[sizeof v];
  std::memcpy(b, &v, sizeof v);
  for (std::size_t k = sizeof v; k-- > 0;) s += b[k];
}

pcl::PointCloud<pcl::PointXYZRGBNormal> sampleCloud(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-10.f, 10.f);
  pcl::PointCloud<pcl::PointXYZRGBNormal> c;
  for (std::size_t i = 0; i < n; ++i) {
    pcl::PointXYZRGBNormal p;
    p.x = u(rng);
    p.y = u(rng);
    p.z = u(rng);
    p.r = static_cast<std::uint8_t>(rng());
    p.g = static_cast<std::uint8_t>(rng());
    p.b = static_cast<std::uint8_t>(rng());
    p.a = static_cast<std::uint8_t>(rng());
    p.normal_x = u(rng);
    p.normal_y = u(rng);
    p.normal_z = u(rng);
    p.curvature = u(rng);
    c.push_back(p);
  }
  return c;
}

// --- valid files: identical to PCL --------------------------------------------------------------

TEST_F(CloudReader, EveryDataFileReadsAsPCLReadsIt) {
  std::size_t files = 0;
  for (const std::string& d : {kData, kDemo})
    for (const auto& entry : fs::directory_iterator(d)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".pcd" && ext != ".ply") continue;
      expectSameAsPCL(entry.path().string());
      ++files;
    }
  EXPECT_GE(files, 9u); // 3 + 2 in test/data, 2 + 2 in data
}

TEST_F(CloudReader, PCDWrittenByPCLInEveryEncoding) {
  // More than one cancellation interval of points, with colours and normals.
  const auto cloud = sampleCloud(70000, 1);
  ASSERT_EQ(pcl::io::savePCDFileASCII(path("a.pcd"), cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinary(path("b.pcd"), cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(path("c.pcd"), cloud), 0);
  for (const char* name : {"a.pcd", "b.pcd", "c.pcd"}) expectSameAsPCL(path(name));

  // From a PCLPointCloud2 PCL writes the struct's padding as "_" fields (only correctly when
  // the fields are in offset order, which PointXYZRGBNormal's are not).
  pcl::PointCloud<pcl::PointXYZRGBA> rgba;
  pcl::copyPointCloud(cloud, rgba);
  pcl::PCLPointCloud2 blob;
  pcl::toPCLPointCloud2(rgba, blob);
  pcl::PCDWriter writer;
  ASSERT_EQ(writer.writeBinary(path("padded.pcd"), blob), 0);
  ASSERT_NE(slurp(path("padded.pcd")).find("FIELDS x y z _"), std::string::npos);
  expectSameAsPCL(path("padded.pcd"));
  ASSERT_EQ(writer.writeBinaryCompressed(path("padded_c.pcd"), blob), 0);
  expectSameAsPCL(path("padded_c.pcd"));

  // Organized, with NaNs.
  pcl::PointCloud<pcl::PointXYZ> grid(40, 30);
  for (std::size_t i = 0; i < grid.size(); ++i)
    grid[i] = i % 7 ? pcl::PointXYZ(0.5f * i, 1.f, -2.f * i)
                    : pcl::PointXYZ(std::nanf(""), std::nanf(""), std::nanf(""));
  ASSERT_EQ(pcl::io::savePCDFileASCII(path("grid.pcd"), grid), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(path("grid_c.pcd"), grid), 0);
  expectSameAsPCL(path("grid.pcd"));
  expectSameAsPCL(path("grid_c.pcd"));
  pcl::PCLPointCloud2 ours;
  ASSERT_EQ(readPCD(path("grid.pcd"), ours), "");
  EXPECT_EQ(ours.width, 40u);
  EXPECT_EQ(ours.height, 30u);
  EXPECT_TRUE(std::isnan(valueAt<float>(ours, 0, 0)));
  EXPECT_FLOAT_EQ(valueAt<float>(ours, 1, 0), 0.5f);
}

TEST_F(CloudReader, PCDHeadersOfOtherTypesAndVersions) {
  // Every TYPE/SIZE combination, COUNT > 1, DOS line ends, no VERSION, no WIDTH/HEIGHT.
  const std::string all = "# no version\r\nFIELDS a b c d e f g h i j k\r\n"
                          "SIZE 1 1 2 2 4 4 4 8 8 8 1\r\nTYPE I U I U I U F I U F U\r\n"
                          "COUNT 1 1 1 1 1 1 3 1 1 1 2\r\nPOINTS 2\r\nDATA ascii\r\n"
                          "-5 250 -300 60000 -70000 4000000000 1.5 nan -0.1 -9223372036854775808 "
                          "1234567890123456 0.25 3 4\r\n"
                          "\n"
                          "1 2 3 4 5 6 7 8 9 10 11 12 13 14\r\n";
  // (PCL parses 64-bit integers through a double, so the one above has no more than 53 bits.)
  expectSameAsPCL(write("types.pcd", all));
  pcl::PCLPointCloud2 c;
  ASSERT_EQ(readPCD(path("types.pcd"), c), "");
  EXPECT_EQ(c.width, 2u);
  EXPECT_EQ(c.height, 1u);
  EXPECT_EQ(c.point_step, 1 + 1 + 2 + 2 + 4 + 4 + 12 + 8 + 8 + 8 + 2u);
  EXPECT_EQ(c.fields[6].count, 3u);
  EXPECT_EQ(c.fields[7].datatype, Field::INT64);
  EXPECT_EQ(c.fields[10].offset, c.point_step - 2);
  EXPECT_EQ(valueAt<std::int8_t>(c, 0, 0), -5);
  EXPECT_EQ(valueAt<std::uint32_t>(c, 0, 5), 4000000000u);
  EXPECT_FLOAT_EQ(valueAt<float>(c, 0, 6), 1.5f);
  EXPECT_EQ(valueAt<std::int64_t>(c, 0, 7), std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(valueAt<std::uint64_t>(c, 0, 8), 1234567890123456u);
  EXPECT_EQ(c.data[1 * c.point_step + c.fields[10].offset + 1], 14);

  // Non-finite floats (PCL itself understands only "nan").
  ASSERT_EQ(readPCD(write("inf.pcd", xyzHeader("1", "ascii") + "inf -inf NaN\n"), c), "");
  EXPECT_TRUE(std::isinf(valueAt<float>(c, 0, 0)) && valueAt<float>(c, 0, 0) > 0);
  EXPECT_TRUE(std::isinf(valueAt<float>(c, 0, 1)) && valueAt<float>(c, 0, 1) < 0);
  EXPECT_TRUE(std::isnan(valueAt<float>(c, 0, 2)));

  // PCD v0.5: only FIELDS; every field is a float.
  expectSameAsPCL(write("old.pcd", "COLUMNS x y z\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n"));
}

TEST_F(CloudReader, PLYWrittenByPCL) {
  const auto full = sampleCloud(1500, 2);
  pcl::PointCloud<pcl::PointXYZRGB> rgb;
  pcl::PointCloud<pcl::PointXYZRGBA> rgba;
  pcl::PointCloud<pcl::PointNormal> normals;
  pcl::copyPointCloud(full, rgb);
  pcl::copyPointCloud(full, rgba);
  pcl::copyPointCloud(full, normals);
  ASSERT_EQ(pcl::io::savePLYFile(path("rgb_a.ply"), rgb, false), 0);
  ASSERT_EQ(pcl::io::savePLYFileBinary(path("rgb_b.ply"), rgb), 0);
  ASSERT_EQ(pcl::io::savePLYFile(path("rgba_a.ply"), rgba, false), 0);
  ASSERT_EQ(pcl::io::savePLYFileBinary(path("rgba_b.ply"), rgba), 0);
  ASSERT_EQ(pcl::io::savePLYFileBinary(path("normals.ply"), normals), 0);
  for (const char* name : {"rgb_a.ply", "rgb_b.ply", "rgba_a.ply", "rgba_b.ply", "normals.ply"})
    expectSameAsPCL(path(name));

  pcl::PCLPointCloud2 c;
  ASSERT_EQ(readPLY(path("rgba_b.ply"), c, nullptr), "");
  ASSERT_EQ(c.fields.size(), 4u);
  EXPECT_EQ(c.fields[3].name, "rgba");
  EXPECT_EQ(c.fields[3].datatype, Field::UINT32);
  EXPECT_EQ(valueAt<std::uint32_t>(c, 5, 3), full[5].rgba);
  ASSERT_EQ(readPLY(path("rgb_a.ply"), c, nullptr), "");
  EXPECT_EQ(c.fields[3].name, "rgb");
  EXPECT_EQ(c.fields[3].datatype, Field::FLOAT32);
  EXPECT_EQ(valueAt<std::uint32_t>(c, 5, 3), full[5].rgba & 0xffffffu);
  ASSERT_EQ(readPLY(path("normals.ply"), c, nullptr), "");
  EXPECT_EQ(c.fields[3].name, "normal_x");

  // Organized clouds: with a camera element, and (use_camera off) as a range_grid in which
  // invalid points have no vertex.
  pcl::PointCloud<pcl::PointXYZRGB> grid(20, 15);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    grid[i] = rgb[i];
    if (i % 5 == 0) grid[i].x = grid[i].y = grid[i].z = std::nanf("");
  }
  pcl::PCLPointCloud2 blob;
  pcl::toPCLPointCloud2(grid, blob);
  pcl::PLYWriter writer;
  ASSERT_EQ(pcl::io::savePLYFile(path("camera.ply"), grid, false), 0);
  ASSERT_EQ(writer.write(path("range_a.ply"), blob, Eigen::Vector4f::Zero(),
                         Eigen::Quaternionf::Identity(), false, false),
            0);
  ASSERT_EQ(writer.write(path("range_b.ply"), blob, Eigen::Vector4f::Zero(),
                         Eigen::Quaternionf::Identity(), true, false),
            0);
  const std::string range_header = slurp(path("range_b.ply")).substr(0, 2000);
  ASSERT_NE(range_header.find("element vertex 240\n"), std::string::npos);
  ASSERT_NE(range_header.find("element range_grid 300\n"), std::string::npos);
  for (const char* name : {"camera.ply", "range_a.ply", "range_b.ply"}) {
    expectSameAsPCL(path(name));
    ASSERT_EQ(readPLY(path(name), c, nullptr), "");
    EXPECT_EQ(c.width, 20u);
    EXPECT_EQ(c.height, 15u);
  }
  EXPECT_TRUE(std::isnan(valueAt<float>(c, 0, 0)));
  EXPECT_FLOAT_EQ(valueAt<float>(c, 1, 0), grid[1].x);
}

std::string typesPLY(const std::string& format) {
  return "ply\nformat " + format +
         " 1.0\ncomment every scalar type\nobj_info written by hand\n"
         "element vertex 2\n"
         "property float32 x\nproperty float y\nproperty double z\nproperty char a\n"
         "property uint8 b\nproperty int16 c\nproperty ushort d\nproperty int e\n"
         "property uint32 f\nproperty float64 g\nproperty uchar intensity\n"
         "property uchar diffuse_red\nproperty uchar diffuse_green\nproperty uchar diffuse_blue\n"
         "property float nx\nproperty float ny\nproperty float nz\n"
         "end_header\n";
}

void appendTypesVertex(std::string& s, bool big, int i) {
  auto put = [&](auto v) { big ? appendBE(s, v) : appendLE(s, v); };
  put(1.5f + i);
  put(-2.25f);
  put(3.125 * i);
  put(static_cast<std::int8_t>(-100));
  put(static_cast<std::uint8_t>(200 + i));
  put(static_cast<std::int16_t>(-30000));
  put(static_cast<std::uint16_t>(60000));
  put(static_cast<std::int32_t>(-2000000000));
  put(static_cast<std::uint32_t>(4000000000u));
  put(1e300);
  put(static_cast<std::uint8_t>(77));
  put(static_cast<std::uint8_t>(0x12));
  put(static_cast<std::uint8_t>(0x34));
  put(static_cast<std::uint8_t>(0x56));
  put(0.f);
  put(1.f);
  put(0.f);
}

void expectTypesCloud(const pcl::PCLPointCloud2& c) {
  ASSERT_EQ(c.fields.size(), 15u);
  EXPECT_EQ(c.width, 2u);
  EXPECT_FLOAT_EQ(valueAt<float>(c, 1, 0), 2.5f);
  EXPECT_DOUBLE_EQ(valueAt<double>(c, 1, 2), 3.125);
  EXPECT_EQ(valueAt<std::int8_t>(c, 0, 3), -100);
  EXPECT_EQ(valueAt<std::uint8_t>(c, 1, 4), 201);
  EXPECT_EQ(valueAt<std::int16_t>(c, 0, 5), -30000);
  EXPECT_EQ(valueAt<std::uint16_t>(c, 0, 6), 60000);
  EXPECT_EQ(valueAt<std::int32_t>(c, 0, 7), -2000000000);
  EXPECT_EQ(valueAt<std::uint32_t>(c, 0, 8), 4000000000u);
  EXPECT_DOUBLE_EQ(valueAt<double>(c, 0, 9), 1e300);
  EXPECT_EQ(c.fields[10].name, "intensity");
  EXPECT_EQ(c.fields[10].datatype, Field::FLOAT32);
  EXPECT_FLOAT_EQ(valueAt<float>(c, 0, 10), 77.f);
  EXPECT_EQ(c.fields[11].name, "rgb");
  EXPECT_EQ(valueAt<std::uint32_t>(c, 0, 11), 0x123456u);
  EXPECT_EQ(c.fields[13].name, "normal_y");
  EXPECT_FLOAT_EQ(valueAt<float>(c, 0, 13), 1.f);
}

TEST_F(CloudReader, PLYOfEveryScalarTypeAndByteOrder) {
  std::string little = typesPLY("binary_little_endian"), big = typesPLY("binary_big_endian");
  for (int i = 0; i < 2; ++i) {
    appendTypesVertex(little, false, i);
    appendTypesVertex(big, true, i);
  }
  const std::string ascii = typesPLY("ascii") +
                            "1.5 -2.25 0 -100 200 -30000 60000 -2000000000 4000000000 1e300 77 18 "
                            "52 86 0 1 0\n2.5 -2.25 3.125 -100 201 -30000 60000 -2000000000 "
                            "4000000000 1e+300 77 18 52 86 0 1 0";
  for (const auto& [name, bytes] : {std::pair<std::string, std::string>{"le.ply", little},
                                    {"be.ply", big},
                                    {"ascii.ply", ascii}}) {
    SCOPED_TRACE(name);
    expectSameAsPCL(write(name, bytes));
    pcl::PCLPointCloud2 c;
    ASSERT_EQ(readPLY(path(name), c, nullptr), "");
    expectTypesCloud(c);
  }
}

TEST_F(CloudReader, PLYListInVertexIsSkipped) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
                  "property list uchar int tags\nproperty float y\nproperty float z\n"
                  "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 2; ++i) {
    appendLE(s, 1.f * i);
    appendLE(s, static_cast<std::uint8_t>(i + 1)); // lists of different lengths
    for (int k = 0; k <= i; ++k) appendLE(s, static_cast<std::int32_t>(k));
    appendLE(s, 2.f * i);
    appendLE(s, 3.f * i);
  }
  appendLE(s, static_cast<std::uint8_t>(2));
  appendLE(s, std::int32_t{0});
  appendLE(s, std::int32_t{1});
  pcl::PCLPointCloud2 c;
  std::size_t faces = 0;
  ASSERT_EQ(readPLY(write("list.ply", s), c, &faces), "");
  ASSERT_EQ(c.fields.size(), 3u);
  EXPECT_EQ(c.fields[1].name, "y");
  EXPECT_EQ(c.point_step, 12u);
  EXPECT_FLOAT_EQ(valueAt<float>(c, 1, 1), 2.f);
  EXPECT_FLOAT_EQ(valueAt<float>(c, 1, 2), 3.f);
  EXPECT_EQ(faces, 1u);
}

TEST_F(CloudReader, PLYFaceElementBeforeVertex) {
  for (const bool ascii : {false, true}) {
    SCOPED_TRACE(ascii ? "ascii" : "binary");
    std::string s = std::string("ply\nformat ") + (ascii ? "ascii" : "binary_little_endian") +
                    " 1.0\nelement face 2\nproperty list uchar int vertex_indices\n"
                    "property uchar flags\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nend_header\n";
    if (ascii) {
      s += "3 0 1 2 9\n4 0 1 2 0 9\n1 2 3\n4 5 6\n7 8 9\n";
    } else {
      for (const int n : {3, 4}) {
        appendLE(s, static_cast<std::uint8_t>(n));
        for (int k = 0; k < n; ++k) appendLE(s, static_cast<std::int32_t>(k % 3));
        appendLE(s, static_cast<std::uint8_t>(9));
      }
      for (int k = 1; k <= 9; ++k) appendLE(s, static_cast<float>(k));
    }
    pcl::PCLPointCloud2 c;
    std::size_t faces = 0;
    ASSERT_EQ(readPLY(write("faces_first.ply", s), c, &faces), "");
    EXPECT_EQ(faces, 2u);
    ASSERT_EQ(c.width, 3u);
    EXPECT_FLOAT_EQ(valueAt<float>(c, 0, 0), 1.f);
    EXPECT_FLOAT_EQ(valueAt<float>(c, 2, 2), 9.f);
  }
}

TEST_F(CloudReader, PLYAlphaWithoutColourStaysAField) {
  // PCL aborts on this (amendProperty asserts that "rgb" exists).
  pcl::PCLPointCloud2 c;
  ASSERT_EQ(readPLY(write("alpha.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                       "property uchar alpha\nend_header\n1 200\n"),
                    c, nullptr),
            "");
  ASSERT_EQ(c.fields.size(), 2u);
  EXPECT_EQ(c.fields[1].name, "alpha");
  EXPECT_EQ(valueAt<std::uint8_t>(c, 0, 1), 200);
}

// --- broken and hostile files
// -----------------------------------------------------------------------

TEST_F(CloudReader, MissingFileAndNonRegularFiles) {
  pcl::PCLPointCloud2 c;
  const std::string missing = path("missing.pcd");
  const std::string m = readPCD(missing, c);
  EXPECT_EQ(m.rfind("cannot read '" + missing + "': ", 0), 0u) << m;
  expectError(path("missing.ply"), "cannot read");

  fs::create_directories(path("x.pcd"));
  fs::create_directories(path("x.ply"));
  ASSERT_EQ(::mkfifo(path("fifo.pcd").c_str(), 0600), 0);
  const auto start = std::chrono::steady_clock::now();
  for (const char* name : {"x.pcd", "x.ply", "fifo.pcd"})
    expectError(path(name), "not a regular file");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_NE(readPCD("/dev/null", c), "");
}

TEST_F(CloudReader, EmptyHeaderOnlyAndTruncatedHeaders) {
  expectError(write("empty.pcd", ""), "empty");
  expectError(write("empty.ply", ""), "empty");
  expectError(write("header_only.pcd", xyzHeader("10", "binary")), "only 0 bytes");
  expectError(write("header_only_a.pcd", xyzHeader("10", "ascii")), "only 0 bytes");
  expectError(write("header_only_c.pcd", xyzHeader("10", "binary_compressed")));
  expectError(write("header_only.ply",
                    "ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\n"
                    "end_header\n"),
              "10 vertices");
  const std::string full = xyzHeader("10", "binary");
  expectError(write("cut_header.pcd", full.substr(0, full.find("TYPE") + 3)), "header");
  expectError(write("cut_header.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty fl"),
              "property");
  expectError(write("cut_header2.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"), "end_header");
  expectError(write("no_data_line.pcd", full.substr(0, full.find("DATA"))), "DATA");
}

TEST_F(CloudReader, TruncatedData) {
  const auto cloud = sampleCloud(300, 3);
  ASSERT_EQ(pcl::io::savePCDFileBinary(path("b.pcd"), cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(path("c.pcd"), cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileASCII(path("a.pcd"), cloud), 0);
  pcl::PointCloud<pcl::PointXYZRGB> rgb;
  pcl::copyPointCloud(cloud, rgb);
  ASSERT_EQ(pcl::io::savePLYFileBinary(path("b.ply"), rgb), 0);
  ASSERT_EQ(pcl::io::savePLYFileASCII(path("a.ply"), rgb), 0);

  // Binary data: every cut is detected.
  for (const char* name : {"b.pcd", "c.pcd", "b.ply"}) {
    const std::string bytes = slurp(path(name));
    const std::size_t header = bytes.find(isPLY(name) ? "end_header\n" : "DATA");
    ASSERT_NE(header, std::string::npos);
    for (std::size_t cut = header + 1; cut < bytes.size(); cut += 1 + cut % 61)
      expectError(write(std::string("cut_") + name, bytes.substr(0, cut)));
  }
  // ASCII: a lost line is.
  for (const char* name : {"a.pcd", "a.ply"}) {
    const std::string bytes = slurp(path(name));
    const std::size_t header = bytes.find(isPLY(name) ? "end_header\n" : "DATA");
    const std::size_t last_lines = bytes.rfind('\n', bytes.size() / 2);
    ASSERT_GT(last_lines, header);
    expectError(write(std::string("cut_") + name, bytes.substr(0, last_lines + 1)));
  }
  // An ASCII point with too few values.
  expectError(write("short_line.pcd", xyzHeader("2", "ascii") + "1 2 3\n4      5\n"), "2 values");
  expectError(write("long_line.pcd", xyzHeader("2", "ascii") + "1 2 3\n4 5 6 7\n"), "4 values");
  expectError(write("bad_value.pcd", xyzHeader("1", "ascii") + "1 2 zz\n"), "'zz'");
}

TEST_F(CloudReader, GarbageBytes) {
  std::mt19937 rng(4);
  for (int round = 0; round < 20; ++round) {
    std::string bytes(100 + round * 397, '\0');
    for (auto& b : bytes) b = static_cast<char>(rng());
    expectError(write("garbage.pcd", bytes));
    expectError(write("garbage.ply", bytes));
    // Garbage after a valid header.
    expectError(write("garbage_a.pcd", xyzHeader("1000", "ascii") + bytes));
  }
  expectError(write("text.pcd", "hello world\n"), "not a PCD file");
  expectError(write("text.ply", "plyx\n"), "not a PLY file");
}

TEST_F(CloudReader, HeaderCountsThatDoNotFitTheFile) {
  const std::string body(24576, '\0');
  for (const char* data : {"binary", "ascii", "binary_compressed"}) {
    SCOPED_TRACE(data);
    for (const char* n : {"4294967296", "4294967295", "-5", "1e9", "1000000000", "+3", " "}) {
      SCOPED_TRACE(n);
      expectError(write("count.pcd", xyzHeader(n, data) + body));
      expectError(write("count_points.pcd",
                        pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", "1", "1", n, data) + body));
      expectError(write("count_height.pcd",
                        pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", "1", n, n, data) + body));
    }
  }
  expectError(write("1e9.pcd", xyzHeader("1000000000", "binary") + body),
              "header declares 1000000000 points (12 bytes each) but the file holds only 24576 "
              "bytes of data");
  // Organized: 65536 x 65536 overflows 32 bits but not 64.
  expectError(
      write("square.pcd",
            pcdHeader("x", "4", "F", "1", "65536", "65536", "4294967296", "binary") + body));

  for (const char* n :
       {"4294967296", "4294967295", "-5", "1e9", "1000000000", "18446744073709551616"}) {
    SCOPED_TRACE(n);
    const std::string ply = std::string("ply\nformat binary_little_endian 1.0\nelement vertex ") +
                            n + "\nproperty float x\nend_header\n" + body;
    expectError(write("count.ply", ply));
    const std::string faces = std::string("ply\nformat ascii 1.0\nelement vertex 1\nproperty float "
                                          "x\nelement face ") +
                              n + "\nproperty list uchar int vertex_indices\nend_header\n1\n";
    expectError(write("faces.ply", faces));
  }
  expectError(write("4g.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 4294967296\n"
                              "property float x\nend_header\n" +
                                  body),
              "4294967296");
}

TEST_F(CloudReader, MalformedPCDHeaders) {
  const std::string body = "1 2 3\n";
  expectError(write("mismatch.pcd",
                    pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", "2", "2", "3", "ascii") + body),
              "POINTS 3 is not WIDTH 2 x HEIGHT 2");
  expectError(write("size3.pcd",
                    pcdHeader("x y z", "4 3 4", "F F F", "1 1 1", "1", "1", "1", "ascii") + body),
              "SIZE 3");
  expectError(write("typex.pcd",
                    pcdHeader("x y z", "4 4 4", "F X F", "1 1 1", "1", "1", "1", "ascii") + body),
              "TYPE 'X'");
  expectError(write("float2.pcd",
                    pcdHeader("x y z", "4 2 4", "F F F", "1 1 1", "1", "1", "1", "ascii") + body),
              "SIZE 2 with TYPE F");
  expectError(write("count0.pcd",
                    pcdHeader("x y z", "4 4 4", "F F F", "1 0 1", "1", "1", "1", "ascii") + body),
              "COUNT 0");
  for (const char* huge : {"4294967295", "4294967296", "100000000", "99999999999999999999"})
    expectError(write("count_huge.pcd",
                      pcdHeader("x y z", "4 4 4", "F F F", std::string("1 ") + huge + " 1", "1",
                                "1", "1", "binary") +
                          std::string(64, '\0')));
  expectError(write("fewer_sizes.pcd",
                    pcdHeader("x y z", "4 4", "F F F", "1 1 1", "1", "1", "1", "ascii") + body),
              "SIZE lists 2 values for 3 fields");
  expectError(write("no_fields.pcd", "VERSION 0.7\nPOINTS 1\nDATA ascii\n1\n"), "FIELDS");
  expectError(write("data_kind.pcd", xyzHeader("1", "binary_lzma") + body), "DATA");
  expectError(write("viewpoint.pcd", "FIELDS x\nVIEWPOINT 0 0 0\nPOINTS 1\nDATA ascii\n1\n"),
              "VIEWPOINT");
  expectError(write("height_no_width.pcd", "FIELDS x\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1\n"),
              "WIDTH");
}

/// A binary_compressed file of xyz points whose block is given whole.
std::string compressedFile(std::uint64_t points, std::uint32_t compressed,
                           std::uint32_t uncompressed, const std::string& block) {
  std::string s = xyzHeader(std::to_string(points), "binary_compressed");
  appendLE(s, compressed);
  appendLE(s, uncompressed);
  return s + block;
}

TEST_F(CloudReader, CompressedBlocksThatLie) {
  std::vector<float> xyz(3 * 100);
  for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = static_cast<float>(i % 17);
  std::string packed(2000, '\0');
  const unsigned n = pcl::lzfCompress(xyz.data(), 1200, packed.data(), 2000);
  ASSERT_GT(n, 0u);
  packed.resize(n);
  pcl::PCLPointCloud2 c;
  ASSERT_EQ(readPCD(write("good_c.pcd", compressedFile(100, n, 1200, packed)), c), "");
  // The block holds x for all points, then y, then z.
  EXPECT_FLOAT_EQ(valueAt<float>(c, 1, 0), xyz[1]);
  EXPECT_FLOAT_EQ(valueAt<float>(c, 1, 1), xyz[101]);

  expectError(write("lie_uncompressed.pcd", compressedFile(100, n, 1201, packed)), "1201");
  expectError(write("lie_compressed.pcd", compressedFile(100, n + 1000, 1200, packed)),
              "compressed block");
  expectError(write("lie_short.pcd", compressedFile(100, n - 1, 1200, packed)), "corrupt");
  // A million points claimed by 24 bytes.
  expectError(write("lie_huge.pcd", compressedFile(1000000, 24, 12000000, std::string(200000, 1))),
              "cannot expand");
  // Padding, which compressed blocks leave out, must not make a tiny file a huge cloud.
  expectError(write("padding_c.pcd", pcdHeader("x _", "4 1", "F U", "1 100000000", "1", "1", "1",
                                               "binary_compressed") +
                                         std::string("\x05\0\0\0\x04\0\0\0\x03\0\0\x80\x3f", 13)),
              "compressed data can hold");
  expectError(write("lie_max.pcd", compressedFile(1000, 0xffffffffu, 0xffffffffu, packed)));

  // Back-references before the start of the output, and past the end of the input.
  for (const std::string& bad :
       {std::string("\x20\x05", 2), std::string("\x01\x41\x42\xe0\xff\x10", 6),
        std::string("\x05\x41", 2), std::string("\x01\x41\x42\xe0", 4),
        std::string("\x00\x41\x20", 3)}) {
    std::string block = bad + std::string(64, '\0');
    expectError(
        write("bad_ref.pcd", compressedFile(1, static_cast<std::uint32_t>(bad.size()), 12, block)),
        "corrupt");
  }
  // Random damage to a real compressed file never gets past the checks unnoticed.
  const std::string milk = slurp(kData + "/milk.pcd");
  const std::size_t block = milk.find("DATA binary_compressed\n") + 23;
  std::mt19937 rng(5);
  for (int round = 0; round < 200; ++round) {
    std::string bytes = milk;
    for (int k = 0; k < 1 + round % 4; ++k)
      bytes[block + 8 + rng() % (bytes.size() - block - 8)] ^= static_cast<char>(1 + rng() % 255);
    pcl::PCLPointCloud2 out;
    const std::string message = readPCD(write("damaged.pcd", bytes), out);
    if (!message.empty()) {
      EXPECT_EQ(message.find('\n'), std::string::npos);
      EXPECT_TRUE(out.data.empty());
    } else {
      EXPECT_EQ(out.data.size(), 13704u * 12u); // damage LZF cannot see, e.g. in a literal
    }
  }
}

TEST_F(CloudReader, RandomDamageIsReportedOrHarmless) {
  const auto cloud = sampleCloud(50, 8);
  pcl::PointCloud<pcl::PointXYZRGB> rgb;
  pcl::copyPointCloud(cloud, rgb);
  ASSERT_EQ(pcl::io::savePCDFileASCII(path("a.pcd"), cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinary(path("b.pcd"), cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(path("c.pcd"), cloud), 0);
  ASSERT_EQ(pcl::io::savePLYFileASCII(path("a.ply"), rgb), 0);
  ASSERT_EQ(pcl::io::savePLYFileBinary(path("b.ply"), rgb), 0);
  std::mt19937 rng(9);
  std::size_t accepted = 0, rejected = 0;
  for (const std::string& file : {path("a.pcd"), path("b.pcd"), path("c.pcd"), path("a.ply"),
                                  path("b.ply"), kData + "/bun_zipper_res4.ply"}) {
    const std::string original = slurp(file);
    const std::string& name = file;
    const std::string target = std::string("damaged") + (isPLY(name) ? ".ply" : ".pcd");
    for (int round = 0; round < 150; ++round) {
      std::string bytes = original;
      // Damage anywhere, but mostly in the header, where the counts are.
      const std::size_t span = round % 2 ? bytes.size() : std::min<std::size_t>(bytes.size(), 400);
      for (int k = 0; k < 1 + round % 3; ++k) {
        const std::size_t at = rng() % std::min(span, bytes.size());
        switch (rng() % 3) {
        case 0:
          bytes[at] = static_cast<char>(rng());
          break;
        case 1:
          bytes.erase(at, 1 + rng() % 8);
          break;
        default:
          bytes.insert(at, 1 + rng() % 3, "09-9 \n"[rng() % 6]);
        }
      }
      pcl::PCLPointCloud2 out;
      std::size_t faces = 0;
      const std::string message = readAny(write(target, bytes), out, &faces);
      if (message.empty()) {
        ++accepted;
        EXPECT_EQ(out.data.size(), std::size_t{out.point_step} * out.width * out.height);
        EXPECT_EQ(out.row_step, out.point_step * out.width);
        for (const auto& f : out.fields)
          EXPECT_LE(f.offset + reader_detail::datatypeSize(f.datatype) * f.count, out.point_step);
      } else {
        ++rejected;
        EXPECT_EQ(message.find('\n'), std::string::npos);
        EXPECT_NE(message.find(path(target)), std::string::npos) << message;
        EXPECT_TRUE(out.data.empty());
      }
    }
  }
  EXPECT_GT(rejected, 100u);
  EXPECT_GT(accepted, 10u); // e.g. a changed digit
}

TEST_F(CloudReader, LzfDecompressorStaysInBounds) {
  using reader_detail::kLzfCorrupt;
  using reader_detail::lzfDecompress;
  std::mt19937 rng(6);
  std::vector<std::uint8_t> data(50000);
  for (std::size_t i = 0; i < data.size(); ++i)
    data[i] = static_cast<std::uint8_t>(i % 300 < 150 ? i % 7 : rng());
  std::vector<std::uint8_t> packed(data.size() * 2), out(data.size());
  const unsigned n = pcl::lzfCompress(data.data(), static_cast<unsigned>(data.size()),
                                      packed.data(), static_cast<unsigned>(packed.size()));
  ASSERT_GT(n, 0u);
  ASSERT_EQ(lzfDecompress(packed.data(), n, out.data(), out.size()), data.size());
  EXPECT_TRUE(out == data);
  // Too small an output buffer, and every truncation of the input.
  EXPECT_EQ(lzfDecompress(packed.data(), n, out.data(), out.size() - 1), kLzfCorrupt);
  for (unsigned cut = 0; cut < n; cut += 1 + cut / 50) {
    const std::size_t r = lzfDecompress(packed.data(), cut, out.data(), out.size());
    EXPECT_TRUE(r == kLzfCorrupt || r < data.size());
  }
  // Random input into exactly sized buffers (run under ASan to see the bounds hold).
  for (int round = 0; round < 2000; ++round) {
    std::vector<std::uint8_t> in(1 + rng() % 64), o(rng() % 128);
    for (auto& b : in) b = static_cast<std::uint8_t>(rng());
    const std::size_t r = lzfDecompress(in.data(), in.size(), o.data(), o.size());
    EXPECT_TRUE(r == kLzfCorrupt || r <= o.size());
  }
}

TEST_F(CloudReader, MalformedPLYHeaders) {
  const std::string v = "element vertex 1\nproperty float x\nend_header\n1\n";
  expectError(write("format.ply", "ply\nformat binary_middle_endian 1.0\n" + v),
              "unknown PLY format 'binary_middle_endian'");
  expectError(write("version.ply", "ply\nformat ascii 2.0\n" + v), "version");
  expectError(write("no_format.ply", "ply\n" + v), "format");
  expectError(write("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\n"
                                "end_header\n1\n"),
              "float128");
  expectError(write("list_float.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"
                                      "property list float int x\nend_header\n1 1\n"),
              "list length type");
  expectError(write("orphan.ply", "ply\nformat ascii 1.0\nproperty float x\n" + v), "property");
  expectError(write("twice.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                 "property float x\nend_header\n1 1\n"),
              "repeated property");
  expectError(write("no_vertex.ply", "ply\nformat ascii 1.0\nelement face 0\nend_header\n"),
              "vertex");
  expectError(write("keyword.ply", "ply\nformat ascii 1.0\nelements vertex 1\n" + v), "unknown");
  expectError(
      write("bad_value.ply", "ply\nformat ascii 1.0\n" + v.substr(0, v.size() - 2) + "x1\n"),
      "'x1'");
  expectError(write("range.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty uchar x\n"
                                 "end_header\n256\n"),
              "'256'");
  // Elements without properties hold no data, whatever their count.
  const auto start = std::chrono::steady_clock::now();
  expectError(write("grid.ply", "ply\nformat ascii 1.0\nelement vertex 4294967295\n"
                                "element range_grid 4294967295\nend_header\n"),
              "vertex_indices");
  pcl::PCLPointCloud2 c;
  EXPECT_EQ(readPLY(write("hollow.ply", "ply\nformat binary_little_endian 1.0\nelement vertex "
                                        "4294967295\nelement camera 4294967295\nend_header\n"),
                    c, nullptr),
            "");
  EXPECT_EQ(c.width, 4294967295u);
  EXPECT_TRUE(c.fields.empty() && c.data.empty());
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  expectError(write("neg_list.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"
                                    "property list char int l\nproperty float x\n"
                                    "end_header\n-1 5\n"),
              "negative");
}

TEST_F(CloudReader, CancelFlagStopsReading) {
  const auto cloud = sampleCloud(100, 7);
  ASSERT_EQ(pcl::io::savePCDFileBinary(path("c.pcd"), cloud), 0);
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::copyPointCloud(cloud, xyz);
  ASSERT_EQ(pcl::io::savePLYFileBinary(path("c.ply"), xyz), 0);
  std::atomic<bool> cancel{true};
  for (const char* name : {"c.pcd", "c.ply"}) {
    pcl::PCLPointCloud2 c;
    EXPECT_EQ(readAny(path(name), c, nullptr, &cancel),
              "reading '" + path(name) + "' was interrupted");
    EXPECT_TRUE(c.data.empty());
  }
  std::atomic<bool> go{false};
  pcl::PCLPointCloud2 c;
  EXPECT_EQ(readPCD(path("c.pcd"), c, &go), "");
  EXPECT_EQ(c.width, 100u);
}

} // namespace
} // namespace pcl_ipd_cli
