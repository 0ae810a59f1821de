// PCD reading without pcl::PCDReader, which crashes on truncated files (see cloud_reader.h).
// The resulting PCLPointCloud2 matches PCL's: fields in header order at offsets that add up
// SIZE * COUNT, "_" padding fields kept as fields, row_step = point_step * width.
#include "cloud_reader.h"

#include <pcl/PCLPointField.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>

namespace pcl_ipd_cli {
namespace {

using namespace reader_detail;
using Field = pcl::PCLPointField;

/// LZF turns 3 input bytes into at most 264 output bytes.
constexpr std::uint64_t kLzfMaxRatio = 88;
/// ASCII values take at least 2 bytes ("0 "); a point may hold at most this many bytes per byte
/// of text, which leaves room for 8-byte values and padding but not for a header's lie.
constexpr std::uint64_t kMaxAsciiExpansion = 16;

enum class Encoding { Ascii, Binary, Compressed };

struct Header {
  std::vector<std::string> names;
  std::vector<std::uint64_t> sizes, counts;
  std::vector<char> types;
  bool have_fields = false, have_width = false, have_height = false, have_points = false;
  std::uint64_t width = 0, height = 0, points = 0;
  Encoding encoding = Encoding::Ascii;
  Viewpoint viewpoint;
};

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

int fieldType(std::uint64_t size, char type) {
  switch (type) {
  case 'I':
    return size == 1   ? Field::INT8
           : size == 2 ? Field::INT16
           : size == 4 ? Field::INT32
           : size == 8 ? Field::INT64
                       : -1;
  case 'U':
    return size == 1   ? Field::UINT8
           : size == 2 ? Field::UINT16
           : size == 4 ? Field::UINT32
           : size == 8 ? Field::UINT64
                       : -1;
  case 'F':
    return size == 4 ? Field::FLOAT32 : size == 8 ? Field::FLOAT64 : -1;
  case 'B':
    return size == 1 ? Field::BOOL : -1;
  default:
    return -1;
  }
}

/// Reads the header up to and including its DATA line; "" or what is wrong.
std::string readHeader(Input& in, Header& h) {
  std::string line;
  std::size_t number = 0;
  for (;;) {
    const Input::Status status = in.line(line, kMaxHeaderLine);
    ++number;
    if (status == Input::Status::TooLong)
      return "header line " + std::to_string(number) + " is longer than 1 MiB";
    if (status == Input::Status::End) {
      if (!in.error().empty()) return in.error();
      if (in.size() == 0) return "empty file";
      return "the header ends before its DATA line";
    }
    const auto tokens = split(line);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    const std::string_view key = tokens[0];
    const std::size_t values = tokens.size() - 1;
    const std::string where = " (header line " + std::to_string(number) + ")";
    auto perField = [&](std::string_view name) -> std::string {
      if (!h.have_fields) return std::string(name) + " before FIELDS" + where;
      if (values != h.names.size())
        return std::string(name) + " lists " + std::to_string(values) + " values for " +
               std::to_string(h.names.size()) + " fields" + where;
      return {};
    };
    auto single = [&](std::uint64_t& out, bool& seen) -> std::string {
      if (seen) return "repeated " + std::string(key) + where;
      if (values != 1 || !parseCount(tokens[1], out))
        return std::string(key) + " '" + printable(values ? tokens[1] : "") +
               "' is not a non-negative integer" + where;
      seen = true;
      return {};
    };

    if (key == "VERSION") continue; // PCL reads every version alike
    if (key == "FIELDS" || key == "COLUMNS") {
      if (h.have_fields) return "repeated FIELDS" + where;
      if (values == 0) return "FIELDS names no fields" + where;
      h.have_fields = true;
      for (std::size_t i = 1; i < tokens.size(); ++i) h.names.emplace_back(tokens[i]);
      // Files older than v0.6 have no SIZE or TYPE; PCL reads them as floats.
      h.sizes.assign(values, 4);
      h.types.assign(values, 'F');
      h.counts.assign(values, 1);
    } else if (key == "SIZE" || key == "COUNT") {
      if (std::string e = perField(key); !e.empty()) return e;
      auto& target = key == "SIZE" ? h.sizes : h.counts;
      for (std::size_t i = 0; i < values; ++i)
        if (!parseCount(tokens[i + 1], target[i]))
          return std::string(key) + " '" + printable(tokens[i + 1]) + "' of field '" +
                 printable(h.names[i]) + "' is not a non-negative integer" + where;
    } else if (key == "TYPE") {
      if (std::string e = perField(key); !e.empty()) return e;
      for (std::size_t i = 0; i < values; ++i) {
        const std::string_view t = tokens[i + 1];
        const char c =
            t.size() == 1 ? static_cast<char>(std::toupper(static_cast<unsigned char>(t[0]))) : '?';
        if (c != 'I' && c != 'U' && c != 'F' && c != 'B')
          return "field '" + printable(h.names[i]) + "' has unknown TYPE '" + printable(t) + "'" +
                 where;
        h.types[i] = c;
      }
    } else if (key == "WIDTH") {
      if (std::string e = single(h.width, h.have_width); !e.empty()) return e;
    } else if (key == "HEIGHT") {
      if (std::string e = single(h.height, h.have_height); !e.empty()) return e;
    } else if (key == "POINTS") {
      if (std::string e = single(h.points, h.have_points); !e.empty()) return e;
    } else if (key == "VIEWPOINT") {
      // Not part of a PCLPointCloud2: handed out beside it.
      double v[7];
      if (values != 7) return "VIEWPOINT needs 7 values" + where;
      for (std::size_t i = 1; i < tokens.size(); ++i)
        if (!parseValue(tokens[i], Field::FLOAT64, reinterpret_cast<std::uint8_t*>(&v[i - 1])) ||
            !std::isfinite(v[i - 1]))
          return "VIEWPOINT value '" + printable(tokens[i]) + "' is not a number" + where;
      std::copy(v, v + 3, h.viewpoint.origin);
      std::copy(v + 3, v + 7, h.viewpoint.orientation);
      h.viewpoint.given = true;
    } else if (key == "DATA") {
      const std::string_view kind = values == 1 ? tokens[1] : std::string_view();
      if (kind == "ascii")
        h.encoding = Encoding::Ascii;
      else if (kind == "binary")
        h.encoding = Encoding::Binary;
      else if (kind == "binary_compressed")
        h.encoding = Encoding::Compressed;
      else
        return "unknown DATA encoding '" + printable(line.substr(4)) + "'" + where;
      return {};
    } else {
      return (number == 1 ? "not a PCD file (it starts with '" : "unknown header line '") +
             printable(line) + "'" + (number == 1 ? ")" : where);
    }
  }
}

/// Turns the header into the cloud's layout; "" or what is wrong.
std::string layout(const Header& h, pcl::PCLPointCloud2& cloud) {
  if (!h.have_fields) return "the header has no FIELDS line";
  if (!h.have_points) return "the header has no POINTS line";
  constexpr std::uint64_t kMax32 = std::numeric_limits<std::uint32_t>::max();
  std::uint64_t width = h.width, height = h.height;
  // PCL's rules for headers that leave WIDTH or HEIGHT out.
  if (!h.have_height) {
    height = 1;
    if (!h.have_width) width = h.points;
  } else if (!h.have_width) {
    return "the header has HEIGHT but no WIDTH";
  }
  if (width > kMax32 || height > kMax32)
    return "WIDTH " + std::to_string(width) + " x HEIGHT " + std::to_string(height) +
           " is more than a point cloud can hold";
  if (width * height != h.points)
    return "POINTS " + std::to_string(h.points) + " is not WIDTH " + std::to_string(width) +
           " x HEIGHT " + std::to_string(height);

  cloud.fields.clear();
  std::uint64_t offset = 0;
  for (std::size_t i = 0; i < h.names.size(); ++i) {
    const std::string& name = h.names[i];
    const int type = fieldType(h.sizes[i], h.types[i]);
    if (type < 0)
      return "field '" + printable(name) + "' has SIZE " + std::to_string(h.sizes[i]) +
             " with TYPE " + h.types[i] + ", which PCD does not allow";
    if (h.counts[i] == 0) return "field '" + printable(name) + "' has COUNT 0";
    std::uint64_t bytes = 0;
    if (!multiply(h.sizes[i], h.counts[i], bytes) || !add(offset, bytes, bytes) || bytes > kMax32)
      return "field '" + printable(name) + "' with COUNT " + std::to_string(h.counts[i]) +
             " makes a point larger than 4 GiB";
    Field f;
    f.name = name;
    f.offset = static_cast<std::uint32_t>(offset);
    f.datatype = static_cast<std::uint8_t>(type);
    f.count = static_cast<std::uint32_t>(h.counts[i]);
    cloud.fields.push_back(f);
    offset = bytes;
  }
  cloud.width = static_cast<std::uint32_t>(width);
  cloud.height = static_cast<std::uint32_t>(height);
  cloud.point_step = static_cast<std::uint32_t>(offset);
  cloud.is_dense = false; // we do not look for NaNs; the engine filters them itself
  return {};
}

std::string points(std::uint64_t n) {
  return std::to_string(n) + (n == 1 ? " point" : " points");
}

std::string tooSmall(std::uint64_t n, const std::string& each, std::uint64_t available) {
  return "header declares " + points(n) + " (" + each + ") but the file holds only " +
         std::to_string(available) + " bytes of data";
}

std::string readBinary(Input& in, pcl::PCLPointCloud2& cloud, std::uint64_t bytes,
                       const std::atomic<bool>* cancel, const std::string& path) {
  cloud.data.resize(bytes); // dataFits() checked it against the file
  const std::uint64_t chunk = kCancelInterval * std::max<std::uint64_t>(cloud.point_step, 1);
  for (std::uint64_t done = 0; done < bytes;) {
    if (cancelled(cancel)) return interrupted(path);
    const std::uint64_t take = std::min(chunk, bytes - done);
    if (!in.read(cloud.data.data() + done, take))
      return in.error().empty() ? problem(path, "the file ended while its data was read")
                                : cannotRead(path, in.error());
    done += take;
  }
  return {};
}

/// binary_compressed: two uint32 (compressed, uncompressed size), then LZF data holding each
/// non-padding field for all points in turn.
std::string readCompressed(Input& in, pcl::PCLPointCloud2& cloud, std::uint64_t n,
                           std::uint64_t bytes, const std::atomic<bool>* cancel,
                           const std::string& path) {
  if (n == 0) return {};
  std::uint64_t packed_step = 0; // PCL writes no "_" padding into compressed data
  for (const auto& f : cloud.fields)
    if (f.name != "_") packed_step += datatypeSize(f.datatype) * f.count;
  const std::uint64_t expected = n * packed_step; // <= bytes, which did not overflow
  std::uint32_t sizes[2];
  if (in.remaining() < sizeof sizes || !in.read(sizes, sizeof sizes))
    return problem(path, "header declares " + points(n) +
                             " but the file ends before the compressed block's sizes");
  const std::uint64_t compressed = sizes[0], uncompressed = sizes[1];
  if (uncompressed != expected)
    return problem(path, "compressed block claims " + std::to_string(uncompressed) +
                             " bytes uncompressed, but " + points(n) + " of " +
                             std::to_string(packed_step) + " bytes need " +
                             std::to_string(expected));
  if (compressed > in.remaining())
    return problem(path, "compressed block claims " + std::to_string(compressed) +
                             " bytes but the file holds only " + std::to_string(in.remaining()));
  if (uncompressed > compressed * kLzfMaxRatio)
    return problem(path, "compressed block of " + std::to_string(compressed) +
                             " bytes cannot expand to the " + std::to_string(uncompressed) +
                             " bytes it claims");
  if (cancelled(cancel)) return interrupted(path);
  // Only now is every size known to be backed by the file.
  std::vector<std::uint8_t> packed(compressed), unpacked(uncompressed);
  if (!in.read(packed.data(), packed.size()))
    return problem(path, "the file ended while its compressed data was read");
  if (lzfDecompress(packed.data(), packed.size(), unpacked.data(), unpacked.size()) != uncompressed)
    return problem(path, "the compressed data is corrupt");
  packed = {};
  cloud.data.assign(bytes, 0);

  std::uint64_t start = 0; // where the current field's run begins in unpacked
  for (const auto& f : cloud.fields) {
    if (f.name == "_") continue;
    const std::size_t size = datatypeSize(f.datatype) * f.count;
    const std::uint8_t* src = unpacked.data() + start;
    std::uint8_t* dst = cloud.data.data() + f.offset;
    for (std::uint64_t i = 0; i < n; ++i, src += size, dst += cloud.point_step) {
      if (i % kCancelInterval == 0 && cancelled(cancel)) return interrupted(path);
      std::memcpy(dst, src, size);
    }
    start += n * size;
  }
  return {};
}

/// Tokens per ASCII point; PCL skips one per padding value too.
std::uint64_t valuesPerPoint(const pcl::PCLPointCloud2& cloud) {
  std::uint64_t values = 0;
  for (const auto& f : cloud.fields) values += f.count;
  return values;
}

/// Whether the data section can hold what the header declares, before anything is allocated.
std::string dataFits(const Input& in, Encoding encoding, const pcl::PCLPointCloud2& cloud,
                     std::uint64_t n, std::uint64_t bytes) {
  const std::uint64_t available = in.remaining();
  if (encoding == Encoding::Binary && bytes > available)
    return tooSmall(n, std::to_string(cloud.point_step) + " bytes each", available);
  // The compressed block's own sizes are checked once read; "_" padding, which it leaves out,
  // must not inflate the cloud beyond what such a block could expand to.
  std::uint64_t limit = 0;
  if (encoding == Encoding::Compressed &&
      (!multiply(available, kLzfMaxRatio, limit) || bytes > limit))
    return "header declares " + points(n) + " of " + std::to_string(cloud.point_step) +
           " bytes, more than the file's " + std::to_string(available) +
           " bytes of compressed data can hold";
  if (encoding != Encoding::Ascii) return {};
  // Each value takes a digit and a separator; the last one may lack its newline.
  const std::uint64_t values = valuesPerPoint(cloud);
  std::uint64_t text = 0, budget = 0;
  if (!multiply(n, values, text) || !multiply(text, 2, text) || text > available + 1)
    return tooSmall(n, std::to_string(values) + " values each", available);
  if (!multiply(available + 1, kMaxAsciiExpansion, budget) || bytes > budget)
    return "header declares " + points(n) + " of " + std::to_string(cloud.point_step) +
           " bytes, far more than the file's " + std::to_string(available) +
           " bytes of text can hold";
  return {};
}

std::string readAscii(Input& in, pcl::PCLPointCloud2& cloud, std::uint64_t n, std::uint64_t bytes,
                      const std::atomic<bool>* cancel, const std::string& path) {
  const std::uint64_t values = valuesPerPoint(cloud);
  cloud.data.assign(bytes, 0); // dataFits() checked it against the file

  std::string line;
  std::uint64_t line_number = 0;
  const std::size_t max_line = kMaxHeaderLine + 128 * static_cast<std::size_t>(values);
  std::vector<std::string_view> tokens;
  for (std::uint64_t i = 0; i < n;) {
    if (i % kCancelInterval == 0 && cancelled(cancel)) return interrupted(path);
    const Input::Status status = in.line(line, max_line);
    ++line_number;
    if (status == Input::Status::TooLong)
      return problem(path, "data line " + std::to_string(line_number) + " is too long");
    if (status == Input::Status::End) {
      if (!in.error().empty()) return cannotRead(path, in.error());
      return problem(path, "the data ends after " + std::to_string(i) + " of " + points(n));
    }
    tokens = split(line);
    if (tokens.empty()) continue; // PCL skips blank lines
    // PCL skips such lines and leaves zeros; a mismatch usually means a wrong COUNT.
    if (tokens.size() != values)
      return problem(path, "point " + std::to_string(i) + " (data line " +
                               std::to_string(line_number) + ") has " +
                               std::to_string(tokens.size()) + " values, the header declares " +
                               std::to_string(values));
    std::uint8_t* point = cloud.data.data() + i * cloud.point_step;
    std::size_t t = 0;
    for (const auto& f : cloud.fields) {
      if (f.name == "_") { // padding stays zero
        t += f.count;
        continue;
      }
      const std::size_t size = datatypeSize(f.datatype);
      for (std::uint32_t c = 0; c < f.count; ++c, ++t)
        if (!parseValue(tokens[t], f.datatype, point + f.offset + c * size))
          return problem(path, "point " + std::to_string(i) + " (data line " +
                                   std::to_string(line_number) + "): '" + printable(tokens[t]) +
                                   "' is not a valid value for field '" + printable(f.name) + "'");
    }
    ++i;
  }
  return {};
}

std::string read(const std::string& path, pcl::PCLPointCloud2& cloud,
                 const std::atomic<bool>* cancel, Viewpoint* viewpoint) {
  Input in;
  Header h;
  if (std::string e = openWithHeader(path, in, h, readHeader); !e.empty()) return e;
  if (viewpoint) *viewpoint = h.viewpoint;
  if (std::string e = layout(h, cloud); !e.empty()) return problem(path, e);
  if (cancelled(cancel)) return interrupted(path);
  std::uint64_t bytes = 0;
  if (!multiply(h.points, cloud.point_step, bytes) ||
      bytes > std::numeric_limits<std::size_t>::max())
    return problem(path, "header declares " + points(h.points) + " of " +
                             std::to_string(cloud.point_step) + " bytes, more than memory holds");
  if (std::string e = dataFits(in, h.encoding, cloud, h.points, bytes); !e.empty())
    return problem(path, e);
  std::uint64_t row_step = 0;
  if (!multiply(cloud.point_step, cloud.width, row_step) ||
      row_step > std::numeric_limits<std::uint32_t>::max())
    return problem(path, "a row of " + std::to_string(cloud.width) + " points of " +
                             std::to_string(cloud.point_step) + " bytes is larger than 4 GiB");
  cloud.row_step = static_cast<std::uint32_t>(row_step);
  switch (h.encoding) {
  case Encoding::Binary:
    return readBinary(in, cloud, bytes, cancel, path);
  case Encoding::Compressed:
    return readCompressed(in, cloud, h.points, bytes, cancel, path);
  default:
    return readAscii(in, cloud, h.points, bytes, cancel, path);
  }
}

} // namespace

std::string openPCDRecords(const std::string& path, PointRecords& records) {
  records = PointRecords();
  Input in;
  Header h;
  if (std::string e = openWithHeader(path, in, h, readHeader); !e.empty()) return e;
  pcl::PCLPointCloud2 cloud;
  if (std::string e = layout(h, cloud); !e.empty()) return problem(path, e);
  if (h.encoding != Encoding::Binary)
    return problem(path, "only DATA binary PCD can be read in pieces");
  bool found[3] = {false, false, false};
  for (const auto& f : cloud.fields)
    for (int a = 0; a < 3; ++a)
      if (f.name == std::string(1, static_cast<char>('x' + a))) {
        if (f.datatype != Field::FLOAT32 && f.datatype != Field::FLOAT64)
          return problem(path, "field " + f.name + " is not FLOAT");
        found[a] = true;
        records.offset[a] = f.offset;
        records.datatype[a] = f.datatype;
      }
  if (!found[0] || !found[1] || !found[2]) return problem(path, "the cloud lacks x, y or z");
  records.count = h.points;
  records.record_bytes = cloud.point_step;
  records.data_offset = in.offset();
  std::uint64_t bytes = 0;
  if (!multiply(h.points, cloud.point_step, bytes) || bytes > in.remaining())
    return problem(
        path, tooSmall(h.points, std::to_string(cloud.point_step) + " bytes each", in.remaining()));
  return {};
}

std::string readPCD(const std::string& path, pcl::PCLPointCloud2& cloud,
                    const std::atomic<bool>* cancel, Viewpoint* viewpoint) {
  cloud = pcl::PCLPointCloud2();
  if (viewpoint) *viewpoint = Viewpoint();
  std::string result;
  try {
    result = read(path, cloud, cancel, viewpoint);
  } catch (const std::bad_alloc&) {
    result = problem(path, "not enough memory to read it");
  } catch (const std::exception& e) {
    result = problem(path, reader_detail::printable(e.what(), 200));
  } catch (...) {
    result = problem(path, "unexpected error while reading it");
  }
  if (!result.empty()) cloud = pcl::PCLPointCloud2();
  return result;
}

} // namespace pcl_ipd_cli
