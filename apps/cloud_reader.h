#pragma once
/// \file cloud_reader.h
/// \brief PCD and PLY readers for files we do not trust.
///
/// PCL 1.13's own readers crash, hang or abort on damaged or hostile input: an empty
/// (PCL issue #5854), truncated or garbage .pcd segfaults in pcl::PCDReader::read, a directory
/// named x.pcd makes its header reader spin forever, `element vertex 4294967296` trips an
/// assertion, and header counts such as 4294967295 throw std::bad_alloc or allocate gigabytes for a
/// file of a few kilobytes. These readers validate every header count against the size of the file
/// before allocating anything, so their memory use is bounded by what the file really holds, and
/// they report every problem as a message instead.
///
/// On valid files they produce what pcl::io::loadPCDFile / loadPLYFile produce (the same fields,
/// offsets, point step, width, height and data bytes), so code written against PCL's layout
/// (packed "rgb"/"rgba" colours, "normal_x" for PLY's "nx", "_" padding) keeps working. Where
/// PCL silently yields wrong data they differ on purpose: an ASCII PCD line with the wrong number
/// of values is an error (PCL leaves a zero point), 64-bit integers keep all their digits (PCL
/// parses them through a double), PLY list properties of vertices are skipped (PCL misreads
/// them), and PLY grid dimensions that disagree with the vertex count are ignored.

#include <pcl/PCLPointCloud2.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace pcl_ipd_cli {

/// \brief A PCD file's VIEWPOINT: the sensor's origin and orientation (a unit quaternion).
struct Viewpoint {
  double origin[3] = {0, 0, 0};
  double orientation[4] = {1, 0, 0, 0}; ///< w, x, y, z
  bool given = false;                   ///< the header had a VIEWPOINT line
};

/// \brief Reads a PCD file (v0.7 and older; DATA ascii, binary or binary_compressed).
/// \param[in] cancel checked now and then; when it becomes true the read stops.
/// \param[out] viewpoint if non-null, the header's VIEWPOINT (as PCL reads it into
/// sensor_origin_ and sensor_orientation_).
/// \return an empty string on success, else one line naming the file and what is wrong with it.
/// Never throws.
std::string readPCD(const std::string& path, pcl::PCLPointCloud2& cloud,
                    const std::atomic<bool>* cancel = nullptr, Viewpoint* viewpoint = nullptr);

/// \brief Reads the vertex element of a PLY file (ascii, binary little- or big-endian).
/// \param[out] faces the number of "face" elements the header declares (0 if none); may be null.
/// \return as readPCD().
std::string readPLY(const std::string& path, pcl::PCLPointCloud2& cloud, std::size_t* faces,
                    const std::atomic<bool>* cancel = nullptr);

/// \brief As readPLY(), and the vertex indices of every face (each checked against the vertex
/// count), for callers that show a mesh.
std::string readPLYMesh(const std::string& path, pcl::PCLPointCloud2& cloud,
                        std::vector<std::vector<std::uint32_t>>& faces,
                        const std::atomic<bool>* cancel = nullptr);

/// \brief Where the coordinates of each point lie in a binary file, for reading it a piece at a
/// time instead of whole (pcl_ipd_reconstruct -max_memory).
struct PointRecords {
  std::uint64_t count = 0;       ///< points in the file
  std::uint64_t data_offset = 0; ///< file offset of the first point's record
  std::uint64_t record_bytes = 0;
  std::uint32_t offset[3] = {0, 0, 0};  ///< of x, y and z within a record
  std::uint8_t datatype[3] = {0, 0, 0}; ///< pcl::PCLPointField FLOAT32 or FLOAT64, host order
};

/// \brief The records of a PCD file with DATA binary and FLOAT x, y and z fields.
/// \return "" or one line saying why the file cannot be read this way (ascii or compressed data
/// among them: those need the whole file in memory). The header counts are checked against the
/// file's size as readPCD() does.
std::string openPCDRecords(const std::string& path, PointRecords& records);
/// \brief The records of a binary little-endian PLY file whose first element is the vertex
/// element, without list properties, with float or double x, y and z.
std::string openPLYRecords(const std::string& path, PointRecords& records);

/// \brief Reads the points of `records` in file order, `chunk` at a time: `each(first, xyz)` gets
/// the index of the first and their coordinates, 3 per point. Only records [begin, end) are
/// read; the others are skipped by seeking. Returns "" or what went wrong; stops, with
/// interrupted(), when `cancel` becomes true.
std::string forEachPointChunk(
    const std::string& path, const PointRecords& records, std::size_t chunk,
    const std::function<void(std::uint64_t first, const std::vector<double>& xyz)>& each,
    const std::atomic<bool>* cancel = nullptr, std::uint64_t begin = 0,
    std::uint64_t end = UINT64_MAX);

/// Shared by the PCD and PLY readers (and tested on their own); not meant for other callers.
namespace reader_detail {

/// \brief Buffered reading of one regular file, tracking how many bytes are left.
class Input {
public:
  enum class Status { Ok, End, TooLong };

  Input() = default;
  Input(const Input&) = delete;
  Input& operator=(const Input&) = delete;
  ~Input();

  /// \return "" or the message for a path that is missing, unreadable or not a regular file.
  std::string open(const std::string& path);

  std::uint64_t size() const { return size_; }
  std::uint64_t offset() const { return base_ + pos_; }
  std::uint64_t remaining() const { return offset() < size_ ? size_ - offset() : 0; }
  /// strerror() of a failed read(2), empty when the file merely ended.
  const std::string& error() const { return error_; }

  /// \brief The next line without its "\n" or "\r\n"; End when nothing is left.
  Status line(std::string& out, std::size_t max_length);
  /// \brief The next whitespace-separated token, valid until the next call; End at end of file.
  Status token(std::string_view& out, std::size_t max_length);
  /// \return false when the file ends (or fails) before n bytes were read.
  bool read(void* dst, std::size_t n);
  /// \return false when fewer than n bytes are left.
  bool skip(std::uint64_t n);

private:
  bool fill();

  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::uint64_t base_ = 0; ///< file offset of buf_[0]
  std::vector<char> buf_;
  std::size_t pos_ = 0, end_ = 0;
  std::string error_;
};

/// \brief Decompresses LZF data (the format PCL's binary_compressed PCD uses) into out.
/// \return the number of bytes written, or kLzfCorrupt if in is malformed or out is too small;
/// never reads or writes outside the two buffers.
constexpr std::size_t kLzfCorrupt = static_cast<std::size_t>(-1);
std::size_t lzfDecompress(const std::uint8_t* in, std::size_t in_size, std::uint8_t* out,
                          std::size_t out_size);

/// \brief Digits only (no sign, no spaces), overflow-checked.
bool parseCount(std::string_view s, std::uint64_t& value);

/// \brief Parses s as a value of the PCLPointField datatype and stores its bytes (host order).
/// Floats take "nan" and "inf"; integers must be in range.
bool parseValue(std::string_view s, std::uint8_t datatype, std::uint8_t* dst);

/// \brief Size in bytes of a PCLPointField datatype, 0 if unknown.
std::size_t datatypeSize(std::uint8_t datatype);

/// \brief s with control and non-ASCII bytes replaced and cut to max_length, for messages.
std::string printable(std::string_view s, std::size_t max_length = 40);

/// \brief "'path': what", on one line.
std::string problem(const std::string& path, const std::string& what);
/// \brief "cannot read 'path': reason" (scripts grep for the prefix).
std::string cannotRead(const std::string& path, const std::string& reason);

/// \brief Opens `path` into `in` and reads its header with `read`, the format's own parser.
/// \return "" or the message, naming the file.
template <class Header, class Read>
std::string openWithHeader(const std::string& path, Input& in, Header& h, Read read) {
  if (std::string e = in.open(path); !e.empty()) return e;
  if (std::string e = read(in, h); !e.empty())
    return in.error().empty() ? problem(path, e) : cannotRead(path, in.error());
  return {};
}

inline bool cancelled(const std::atomic<bool>* cancel) {
  return cancel && cancel->load(std::memory_order_relaxed);
}
std::string interrupted(const std::string& path);

/// \brief a * b, or false on overflow.
inline bool multiply(std::uint64_t a, std::uint64_t b, std::uint64_t& out) {
  return !__builtin_mul_overflow(a, b, &out);
}
inline bool add(std::uint64_t a, std::uint64_t b, std::uint64_t& out) {
  return !__builtin_add_overflow(a, b, &out);
}

/// Longest header line either format accepts: a real one is far shorter, and a file without
/// newlines must not be read whole into one line.
constexpr std::size_t kMaxHeaderLine = std::size_t{1} << 20;

/// Points between two looks at the cancel flag.
constexpr std::uint64_t kCancelInterval = 65536;

} // namespace reader_detail
} // namespace pcl_ipd_cli
