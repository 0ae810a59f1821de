#include "support/mesh_io.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <sstream>

namespace pcl_ipd_test {
namespace {

// Upper bound for reserve() so that a lying header cannot trigger a huge allocation up front.
constexpr std::size_t kMaxReserve = std::size_t(1) << 22;

bool toIndex(double v, int& out) {
  if (!(v == std::floor(v)) || v < INT_MIN || v > INT_MAX) return false; // also rejects NaN
  out = static_cast<int>(v);
  return true;
}

void addFan(const std::vector<int>& poly, Triangles& tris) {
  for (std::size_t k = 1; k + 1 < poly.size(); ++k) tris.push_back({poly[0], poly[k], poly[k + 1]});
}

// Next line that has content once comments are stripped.
bool nextLine(std::istream& in, std::string& line) {
  while (std::getline(in, line)) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r") != std::string::npos) return true;
  }
  return false;
}

bool readOFFImpl(const std::string& path, Points& pts, Triangles& tris) {
  std::ifstream in(path);
  std::string line, magic;
  if (!in || !nextLine(in, line)) return false;
  std::istringstream header(line);
  header >> magic;
  const bool off_suffix = magic.size() >= 3 && magic.compare(magic.size() - 3, 3, "OFF") == 0;
  // "4OFF" and "nOFF" change the vertex layout; they are not supported.
  if (!off_suffix || magic.find_first_of("4n") != std::string::npos) return false;
  long long nv = -1, nf = -1;
  if (!(header >> nv)) { // counts usually follow on the next line
    if (!nextLine(in, line)) return false;
    header.clear();
    header.str(line);
    header >> nv;
  }
  if (!(header >> nf) || nv < 0 || nf < 0) return false;
  pts.reserve(std::min<std::size_t>(static_cast<std::size_t>(nv), kMaxReserve));
  for (long long i = 0; i < nv; ++i) {
    double x, y, z;
    if (!nextLine(in, line)) return false;
    std::istringstream s(line);
    if (!(s >> x >> y >> z)) return false;
    pts.emplace_back(x, y, z);
  }
  std::vector<int> poly;
  for (long long i = 0; i < nf; ++i) {
    long long k;
    if (!nextLine(in, line)) return false;
    std::istringstream s(line);
    if (!(s >> k) || k < 0) return false;
    poly.resize(static_cast<std::size_t>(std::min<long long>(k, 1 << 20)));
    for (int& v : poly)
      if (!(s >> v)) return false; // a count larger than the line also fails here
    addFan(poly, tris);
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// PLY

enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64, Invalid };
enum class Format { Ascii, LittleEndian, BigEndian };

Type parseType(const std::string& s) {
  static const std::pair<const char*, Type> names[] = {
      {"char", Type::Int8},      {"int8", Type::Int8},       {"uchar", Type::UInt8},
      {"uint8", Type::UInt8},    {"short", Type::Int16},     {"int16", Type::Int16},
      {"ushort", Type::UInt16},  {"uint16", Type::UInt16},   {"int", Type::Int32},
      {"int32", Type::Int32},    {"uint", Type::UInt32},     {"uint32", Type::UInt32},
      {"float", Type::Float32},  {"float32", Type::Float32}, {"double", Type::Float64},
      {"float64", Type::Float64}};
  for (const auto& n : names)
    if (s == n.first) return n.second;
  return Type::Invalid;
}

struct Property {
  std::string name;
  Type type = Type::Invalid;
  bool list = false;
  Type count_type = Type::Invalid;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> props;
};

// Reads one value at a time from the body, as text or as raw bytes.
class Body {
public:
  Body(const std::string& data, std::size_t pos, Format format)
      : data_(data), pos_(pos), format_(format) {}

  bool read(Type type, double& v) {
    if (format_ == Format::Ascii) {
      const char* begin = data_.c_str() + pos_;
      char* end = nullptr;
      v = std::strtod(begin, &end);
      if (end == begin) return false;
      pos_ += static_cast<std::size_t>(end - begin);
      return true;
    }
    switch (type) {
    case Type::Int8:
      return binary<std::int8_t>(v);
    case Type::UInt8:
      return binary<std::uint8_t>(v);
    case Type::Int16:
      return binary<std::int16_t>(v);
    case Type::UInt16:
      return binary<std::uint16_t>(v);
    case Type::Int32:
      return binary<std::int32_t>(v);
    case Type::UInt32:
      return binary<std::uint32_t>(v);
    case Type::Float32:
      return binary<float>(v);
    case Type::Float64:
      return binary<double>(v);
    case Type::Invalid:
      break;
    }
    return false;
  }

private:
  template <class T> bool binary(double& v) {
    if (data_.size() - pos_ < sizeof(T)) return false;
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    if ((format_ == Format::BigEndian) != isBigEndianHost()) std::reverse(bytes, bytes + sizeof(T));
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    v = static_cast<double>(value);
    return true;
  }
  static bool isBigEndianHost() {
    const std::uint16_t probe = 1;
    unsigned char first;
    std::memcpy(&first, &probe, 1);
    return first == 0;
  }

  const std::string& data_;
  std::size_t pos_;
  Format format_;
};

bool parseHeader(const std::string& data, Format& format, std::vector<Element>& elements,
                 std::size_t& body) {
  std::size_t pos = 0;
  bool have_format = false;
  for (bool first = true;; first = false) {
    const std::size_t eol = data.find('\n', pos);
    if (eol == std::string::npos) return false;
    std::string line = data.substr(pos, eol - pos);
    pos = eol + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream s(line);
    std::string word;
    s >> word;
    if (first) {
      if (word != "ply") return false;
    } else if (word == "format") {
      std::string f;
      s >> f;
      if (f == "ascii")
        format = Format::Ascii;
      else if (f == "binary_little_endian")
        format = Format::LittleEndian;
      else if (f == "binary_big_endian")
        format = Format::BigEndian;
      else
        return false;
      have_format = true;
    } else if (word == "element") {
      Element e;
      long long count = -1;
      if (!(s >> e.name >> count) || count < 0) return false;
      e.count = static_cast<std::size_t>(count);
      elements.push_back(e);
    } else if (word == "property") {
      Property p;
      std::string type;
      if (elements.empty() || !(s >> type)) return false;
      if (type == "list") {
        std::string count_type;
        p.list = true;
        if (!(s >> count_type >> type)) return false;
        p.count_type = parseType(count_type);
        if (p.count_type == Type::Invalid || p.count_type == Type::Float32 ||
            p.count_type == Type::Float64)
          return false;
      }
      p.type = parseType(type);
      if (p.type == Type::Invalid || !(s >> p.name)) return false;
      elements.back().props.push_back(p);
    } else if (word == "end_header") {
      body = pos;
      return have_format;
    } else if (word != "comment" && word != "obj_info" && !word.empty()) {
      return false;
    }
  }
}

bool readPLYImpl(const std::string& path, Points& pts, Triangles& tris) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Format format = Format::Ascii;
  std::vector<Element> elements;
  std::size_t body_pos = 0;
  if (!parseHeader(data, format, elements, body_pos)) return false;
  Body body(data, body_pos, format);
  bool have_vertices = false;
  std::vector<int> poly;
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    int xyz[3] = {-1, -1, -1}, indices = -1;
    for (std::size_t k = 0; k < e.props.size(); ++k) {
      const Property& p = e.props[k];
      const int axis = p.name == "x" ? 0 : p.name == "y" ? 1 : p.name == "z" ? 2 : -1;
      if (is_vertex && axis >= 0 && !p.list) xyz[axis] = static_cast<int>(k);
      if (is_face && p.list && (p.name == "vertex_indices" || p.name == "vertex_index"))
        indices = static_cast<int>(k);
    }
    if (is_vertex && (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)) return false;
    if (is_face && indices < 0) return false;
    have_vertices = have_vertices || is_vertex;
    if (is_vertex) pts.reserve(std::min(e.count, kMaxReserve));
    if (e.props.empty()) continue; // nothing to read, however large the count claims to be
    for (std::size_t i = 0; i < e.count; ++i) {
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        double value;
        if (!p.list) {
          if (!body.read(p.type, value)) return false;
          for (int a = 0; a < 3; ++a)
            if (static_cast<int>(k) == xyz[a]) v[a] = value;
          continue;
        }
        int n;
        if (!body.read(p.count_type, value) || !toIndex(value, n) || n < 0) return false;
        const bool keep = static_cast<int>(k) == indices;
        if (keep) poly.clear();
        for (int j = 0; j < n; ++j) {
          int idx;
          if (!body.read(p.type, value)) return false;
          if (keep && !toIndex(value, idx)) return false;
          if (keep) poly.push_back(idx);
        }
        if (keep) addFan(poly, tris);
      }
      if (is_vertex) pts.push_back(v);
    }
  }
  return have_vertices;
}

bool clearedOnFailure(bool ok, Points& pts, Triangles& tris) {
  if (!ok) pts.clear(), tris.clear();
  return ok;
}

} // namespace

bool readOFF(const std::string& path, Points& pts, Triangles& tris) {
  pts.clear(), tris.clear();
  try {
    return clearedOnFailure(readOFFImpl(path, pts, tris), pts, tris);
  } catch (const std::exception&) { // e.g. bad_alloc on absurd counts
    return clearedOnFailure(false, pts, tris);
  }
}

bool writeBinaryPLY(const std::string& path, const Points& pts) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << pts.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  for (const auto& p : pts) {
    const float f[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z())};
    out.write(reinterpret_cast<const char*>(f), sizeof f);
  }
  return static_cast<bool>(out.flush());
}

bool readPLY(const std::string& path, Points& pts, Triangles& tris) {
  pts.clear(), tris.clear();
  try {
    return clearedOnFailure(readPLYImpl(path, pts, tris), pts, tris);
  } catch (const std::exception&) {
    return clearedOnFailure(false, pts, tris);
  }
}

} // namespace pcl_ipd_test
