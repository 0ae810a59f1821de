// PLY reading without pcl::PLYReader, which aborts or over-allocates on hostile headers (see
// cloud_reader.h). The vertex element becomes the same PCLPointCloud2 PCL 1.13 makes of it:
//  - one field per scalar property, in file order, of the property's own type;
//  - uchar red/green/blue (or diffuse_*) become one FLOAT32 "rgb" field at red's place holding
//    0x00RRGGBB; a uchar alpha turns it into a UINT32 "rgba" field holding 0xAARRGGBB;
//  - a uchar "intensity" becomes a FLOAT32 field;
//  - nx/ny/nz are renamed normal_x/normal_y/normal_z;
//  - "obj_info num_cols/num_rows" or a "camera" element's viewportx/viewporty organize the
//    cloud, and a "range_grid" element maps grid cells to vertices, empty cells getting NaN in
//    their first float or double of each field and zeros elsewhere.
// One deliberate difference: list properties of the vertex element are skipped (PCL turns the
// first vertex's list length into a field count and misreads every other length).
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

constexpr std::size_t kMaxToken = 4096;
constexpr std::uint32_t kNoVertex = std::numeric_limits<std::uint32_t>::max();
/// An empty range_grid cell costs one byte of file but a whole point of memory; this caps how
/// far such a grid may expand the file.
constexpr std::uint64_t kMaxGridExpansion = 64;

enum class Format { Unknown, Ascii, LittleEndian, BigEndian };

struct Property {
  std::string name;
  std::uint8_t type = 0;       ///< PCLPointField datatype of the value (list items)
  std::uint8_t count_type = 0; ///< list length type, 0 for a scalar
  bool isList() const { return count_type != 0; }
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  Format format = Format::Unknown;
  std::vector<Element> elements;
  std::uint64_t obj_cols = 0, obj_rows = 0; ///< obj_info num_cols / num_rows, 0 if absent
};

bool typeFromName(std::string_view name, std::uint8_t& type) {
  static const struct {
    const char* name;
    const char* alias;
    std::uint8_t type;
  } kTypes[] = {{"char", "int8", Field::INT8},        {"uchar", "uint8", Field::UINT8},
                {"short", "int16", Field::INT16},     {"ushort", "uint16", Field::UINT16},
                {"int", "int32", Field::INT32},       {"uint", "uint32", Field::UINT32},
                {"float", "float32", Field::FLOAT32}, {"double", "float64", Field::FLOAT64}};
  for (const auto& t : kTypes)
    if (name == t.name || name == t.alias) {
      type = t.type;
      return true;
    }
  return false;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::string readHeader(Input& in, Header& h) {
  std::string line;
  if (in.line(line, kMaxHeaderLine) != Input::Status::Ok) {
    if (!in.error().empty()) return in.error();
    return in.size() == 0 ? "empty file" : "not a PLY file (no 'ply' line)";
  }
  if (line != "ply") return "not a PLY file (it starts with '" + printable(line) + "')";
  for (std::size_t number = 2;; ++number) {
    const std::string where = " (header line " + std::to_string(number) + ")";
    const Input::Status status = in.line(line, kMaxHeaderLine);
    if (status == Input::Status::TooLong) return "header line longer than 1 MiB" + where;
    if (status == Input::Status::End)
      return in.error().empty() ? "the header ends before end_header" : in.error();
    const auto t = split(line);
    if (t.empty()) continue;
    const std::string_view key = t[0];
    if (key == "comment") continue;
    if (key == "obj_info") {
      // PCL organizes the cloud by these; anything unparsable is ignored as PCL's atoi does.
      std::uint64_t v = 0;
      if (t.size() >= 3 && parseCount(t[2], v)) {
        if (t[1] == "num_cols") h.obj_cols = v;
        if (t[1] == "num_rows") h.obj_rows = v;
      }
      continue;
    }
    if (key == "end_header") {
      if (h.format == Format::Unknown) return "the header has no format line";
      return {};
    }
    if (key == "format") {
      if (h.format != Format::Unknown) return "repeated format line" + where;
      if (t.size() != 3) return "malformed format line '" + printable(line) + "'" + where;
      if (t[1] == "ascii")
        h.format = Format::Ascii;
      else if (t[1] == "binary_little_endian")
        h.format = Format::LittleEndian;
      else if (t[1] == "binary_big_endian")
        h.format = Format::BigEndian;
      else
        return "unknown PLY format '" + printable(t[1]) + "'" + where;
      if (t[2] != "1.0") return "unsupported PLY version '" + printable(t[2]) + "'" + where;
      continue;
    }
    if (key == "element") {
      Element e;
      if (t.size() != 3) return "malformed element line '" + printable(line) + "'" + where;
      if (!parseCount(t[2], e.count))
        return "element " + printable(t[1]) + " has count '" + printable(t[2]) +
               "', not a non-negative integer" + where;
      e.name = std::string(t[1]);
      for (const auto& other : h.elements)
        if (other.name == e.name) return "repeated element '" + printable(e.name) + "'" + where;
      h.elements.push_back(std::move(e));
      continue;
    }
    if (key == "property") {
      if (h.elements.empty()) return "property before any element" + where;
      Property p;
      const bool list = t.size() == 5 && t[1] == "list";
      if (!list && t.size() != 3)
        return "malformed property line '" + printable(line) + "'" + where;
      const std::string_view type = list ? t[3] : t[1];
      if (!typeFromName(type, p.type))
        return "unknown property type '" + printable(type) + "'" + where;
      if (list) {
        if (!typeFromName(t[2], p.count_type) || p.count_type == Field::FLOAT32 ||
            p.count_type == Field::FLOAT64)
          return "list length type '" + printable(t[2]) + "' is not an integer type" + where;
      }
      p.name = std::string(t.back());
      auto& props = h.elements.back().properties;
      for (const auto& other : props)
        if (other.name == p.name) return "repeated property '" + printable(p.name) + "'" + where;
      props.push_back(std::move(p));
      continue;
    }
    return "unknown header line '" + printable(line) + "'" + where;
  }
}

bool hostIsLittleEndian() {
  const std::uint16_t one = 1;
  std::uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

double asDouble(const std::uint8_t* p, std::uint8_t type) {
  auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  switch (type) {
  case Field::INT8:
    return get(std::int8_t{});
  case Field::UINT8:
    return get(std::uint8_t{});
  case Field::INT16:
    return get(std::int16_t{});
  case Field::UINT16:
    return get(std::uint16_t{});
  case Field::INT32:
    return get(std::int32_t{});
  case Field::UINT32:
    return get(std::uint32_t{});
  case Field::FLOAT32:
    return get(float{});
  default:
    return get(double{});
  }
}

/// Values of the data section in host byte order, from text or binary.
class Values {
public:
  Values(Input& in, Format format, const std::string& path)
      : in_(in), ascii_(format == Format::Ascii),
        swap_(!ascii_ && (format == Format::BigEndian) == hostIsLittleEndian()), path_(path) {}

  /// Reads one value of the given type into dst (8 bytes of room); false on error().
  bool next(std::uint8_t type, std::uint8_t* dst) {
    if (ascii_) {
      std::string_view tok;
      const Input::Status s = in_.token(tok, kMaxToken);
      if (s == Input::Status::Ok && parseValue(tok, type, dst)) return true;
      if (s == Input::Status::Ok)
        what_ = "'" + printable(tok) + "' is not a valid " + typeName(type);
      else
        what_ = s == Input::Status::TooLong ? "a value is too long" : ended();
      return false;
    }
    const std::size_t size = datatypeSize(type);
    if (!in_.read(dst, size)) {
      what_ = ended();
      return false;
    }
    if (swap_) std::reverse(dst, dst + size);
    return true;
  }

  /// Reads a list length; false on error() or for a negative one.
  bool length(std::uint8_t type, std::uint64_t& n) {
    std::uint8_t v[8];
    if (!next(type, v)) return false;
    const double d = asDouble(v, type);
    if (d < 0) {
      what_ = "negative list length";
      return false;
    }
    n = static_cast<std::uint64_t>(d);
    return true;
  }

  bool skip(std::uint8_t type, std::uint64_t n) {
    if (!ascii_) {
      std::uint64_t bytes = 0;
      if (multiply(n, datatypeSize(type), bytes) && in_.skip(bytes)) return true;
      what_ = ended();
      return false;
    }
    std::uint8_t v[8];
    for (std::uint64_t k = 0; k < n; ++k)
      if (!next(type, v)) return false;
    return true;
  }

  bool skipProperty(const Property& p) {
    if (!p.isList()) return skip(p.type, 1);
    std::uint64_t n = 0;
    return length(p.count_type, n) && skip(p.type, n);
  }

  /// What went wrong, as a message.
  std::string error(const std::string& where) const {
    if (!in_.error().empty()) return cannotRead(path_, in_.error());
    return problem(path_, where + ": " + what_);
  }

private:
  std::string ended() const { return "the file ends too early"; }
  static const char* typeName(std::uint8_t type) {
    return type == Field::FLOAT32 || type == Field::FLOAT64 ? "number" : "integer of its type";
  }

  Input& in_;
  bool ascii_, swap_;
  const std::string& path_;
  std::string what_;
};

/// What to do with one vertex property.
struct Action {
  enum Kind { Store, ToFloat, Channel, SkipList } kind = Store;
  std::uint32_t offset = 0;
  unsigned shift = 0; ///< Channel: bit position in the packed colour
};

bool isColour(const std::string& name, const char* channel) {
  return name == channel || name == std::string("diffuse_") + channel;
}

/// The vertex element's fields and what each property contributes to them.
std::string vertexLayout(const Element& vertex, pcl::PCLPointCloud2& cloud,
                         std::vector<Action>& actions) {
  std::uint64_t step = 0;
  int packed = -1; // the "rgb" field the colour channels go into
  auto append = [&](const std::string& name, std::uint8_t type) {
    Field f;
    f.name = name == "nx"   ? "normal_x"
             : name == "ny" ? "normal_y"
             : name == "nz" ? "normal_z"
                            : name;
    f.offset = static_cast<std::uint32_t>(step);
    f.datatype = type;
    f.count = 1;
    cloud.fields.push_back(f);
    step += datatypeSize(type);
    return f.offset;
  };
  for (const auto& p : vertex.properties) {
    if (step > std::numeric_limits<std::uint32_t>::max() - 8)
      return "the vertex element has too many properties";
    Action a;
    if (p.isList()) {
      a.kind = Action::SkipList;
    } else if (p.type == Field::UINT8 && isColour(p.name, "red")) {
      packed = static_cast<int>(cloud.fields.size());
      a.kind = Action::Channel;
      a.offset = append("rgb", Field::FLOAT32);
      a.shift = 16;
    } else if (p.type == Field::UINT8 && packed >= 0 &&
               (isColour(p.name, "green") || isColour(p.name, "blue") || p.name == "alpha")) {
      a.kind = Action::Channel;
      a.offset = cloud.fields[packed].offset;
      a.shift = isColour(p.name, "green") ? 8 : isColour(p.name, "blue") ? 0 : 24;
      if (p.name == "alpha") {
        cloud.fields[packed].name = "rgba";
        cloud.fields[packed].datatype = Field::UINT32;
      }
    } else if (p.type == Field::UINT8 && p.name == "intensity") {
      a.kind = Action::ToFloat;
      a.offset = append(p.name, Field::FLOAT32);
    } else {
      a.offset = append(p.name, p.type);
    }
    actions.push_back(a);
  }
  cloud.point_step = static_cast<std::uint32_t>(step);
  return {};
}

/// The least number of data bytes an element can take.
std::uint64_t minimumBytes(const Element& e, bool ascii) {
  std::uint64_t per = 0;
  for (const auto& p : e.properties)
    per += ascii ? 2 : datatypeSize(p.isList() ? p.count_type : p.type);
  std::uint64_t total = 0;
  return multiply(per, e.count, total) ? total : std::numeric_limits<std::uint64_t>::max();
}

std::string readVertices(Values& values, const Element& vertex, const std::vector<Action>& actions,
                         pcl::PCLPointCloud2& cloud, const std::atomic<bool>* cancel,
                         const std::string& path) {
  cloud.data.assign(vertex.count * cloud.point_step, 0); // checked against the file size
  std::uint8_t v[8];
  for (std::uint64_t i = 0; i < vertex.count; ++i) {
    if (i % kCancelInterval == 0 && cancelled(cancel)) return interrupted(path);
    std::uint8_t* point = cloud.data.data() + i * cloud.point_step;
    for (std::size_t k = 0; k < actions.size(); ++k) {
      const Property& p = vertex.properties[k];
      const Action& a = actions[k];
      const bool ok = a.kind == Action::SkipList ? values.skipProperty(p) : values.next(p.type, v);
      if (!ok)
        return values.error("vertex " + std::to_string(i) + ", property " + printable(p.name));
      if (a.kind == Action::Store) {
        std::memcpy(point + a.offset, v, datatypeSize(p.type));
      } else if (a.kind == Action::ToFloat) {
        const float f = v[0];
        std::memcpy(point + a.offset, &f, sizeof f);
      } else if (a.kind == Action::Channel) {
        std::uint32_t packed = 0;
        std::memcpy(&packed, point + a.offset, sizeof packed);
        packed |= static_cast<std::uint32_t>(v[0]) << a.shift;
        std::memcpy(point + a.offset, &packed, sizeof packed);
      }
    }
  }
  return {};
}

/// An element we only need to get past.
std::string skipElement(Values& values, Input& in, const Element& e, bool ascii,
                        const std::atomic<bool>* cancel, const std::string& path) {
  if (e.properties.empty()) return {};
  const bool fixed = std::none_of(e.properties.begin(), e.properties.end(),
                                  [](const Property& p) { return p.isList(); });
  if (fixed && !ascii) {
    if (cancelled(cancel)) return interrupted(path);
    if (!in.skip(minimumBytes(e, false)))
      return problem(path, "the file ends inside element " + printable(e.name));
    return {};
  }
  for (std::uint64_t i = 0; i < e.count; ++i) {
    if (i % kCancelInterval == 0 && cancelled(cancel)) return interrupted(path);
    for (const auto& p : e.properties)
      if (!values.skipProperty(p)) return values.error(printable(e.name) + " " + std::to_string(i));
  }
  return {};
}

/// range_grid: per grid cell a list of vertex indices, of which PCL uses the first.
std::string readRangeGrid(Values& values, const Element& e, std::uint64_t vertices,
                          std::vector<std::uint32_t>& cells, const std::atomic<bool>* cancel,
                          const std::string& path) {
  cells.assign(e.count, kNoVertex);
  std::uint8_t v[8];
  for (std::uint64_t i = 0; i < e.count; ++i) {
    if (i % kCancelInterval == 0 && cancelled(cancel)) return interrupted(path);
    for (const auto& p : e.properties) {
      const bool indices = p.isList() && (p.name == "vertex_indices" || p.name == "vertex_index");
      if (!indices) {
        if (!values.skipProperty(p)) return values.error("range_grid " + std::to_string(i));
        continue;
      }
      std::uint64_t n = 0;
      if (!values.length(p.count_type, n)) return values.error("range_grid " + std::to_string(i));
      if (n == 0) continue;
      if (!values.next(p.type, v) || !values.skip(p.type, n - 1))
        return values.error("range_grid " + std::to_string(i));
      const double index = asDouble(v, p.type);
      if (!(index >= 0 && index < static_cast<double>(vertices)))
        return problem(path, "range_grid cell " + std::to_string(i) + " refers to vertex " +
                                 printable(std::to_string(index)) + " of " +
                                 std::to_string(vertices));
      cells[i] = static_cast<std::uint32_t>(index);
    }
  }
  return {};
}

/// face: the vertex_indices list of every face, each index checked against the vertex count.
/// Memory grows with the faces actually read, each of which takes bytes of the file.
std::string readFaces(Values& values, const Element& e, std::uint64_t vertices,
                      std::vector<std::vector<std::uint32_t>>& faces,
                      const std::atomic<bool>* cancel, const std::string& path) {
  faces.clear();
  std::uint8_t v[8];
  for (std::uint64_t i = 0; i < e.count; ++i) {
    if (i % kCancelInterval == 0 && cancelled(cancel)) return interrupted(path);
    std::vector<std::uint32_t> face;
    for (const auto& p : e.properties) {
      const bool indices = p.isList() && (p.name == "vertex_indices" || p.name == "vertex_index");
      if (!indices) {
        if (!values.skipProperty(p)) return values.error("face " + std::to_string(i));
        continue;
      }
      std::uint64_t n = 0;
      if (!values.length(p.count_type, n)) return values.error("face " + std::to_string(i));
      for (std::uint64_t k = 0; k < n; ++k) {
        if (!values.next(p.type, v)) return values.error("face " + std::to_string(i));
        const double index = asDouble(v, p.type);
        if (!(index >= 0 && index < static_cast<double>(vertices)))
          return problem(path, "face " + std::to_string(i) + " refers to vertex " +
                                   printable(std::to_string(index)) + " of " +
                                   std::to_string(vertices));
        face.push_back(static_cast<std::uint32_t>(index));
      }
    }
    faces.push_back(std::move(face));
  }
  return {};
}

/// camera: PCL takes the cloud's width and height from viewportx / viewporty.
std::string readCamera(Values& values, const Element& e, std::uint64_t& cols, std::uint64_t& rows) {
  std::uint8_t v[8];
  for (std::uint64_t i = 0; i < e.count; ++i)
    for (const auto& p : e.properties) {
      if (p.isList()) {
        if (!values.skipProperty(p)) return values.error("camera");
        continue;
      }
      if (!values.next(p.type, v)) return values.error("camera");
      const double d = asDouble(v, p.type);
      const bool size = d >= 0 && d <= std::numeric_limits<std::uint32_t>::max();
      if (p.name == "viewportx") cols = size ? static_cast<std::uint64_t>(d) : 0;
      if (p.name == "viewporty") rows = size ? static_cast<std::uint64_t>(d) : 0;
    }
  return {};
}

/// Empty range_grid cells: PCL writes NaN into the first value of float fields.
void fillEmptyCell(const pcl::PCLPointCloud2& cloud, std::uint8_t* point) {
  for (const auto& f : cloud.fields) {
    if (f.datatype == Field::FLOAT32) {
      const float nan = std::numeric_limits<float>::quiet_NaN();
      std::memcpy(point + f.offset, &nan, sizeof nan);
    } else if (f.datatype == Field::FLOAT64) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      std::memcpy(point + f.offset, &nan, sizeof nan);
    }
  }
}

std::string read(const std::string& path, pcl::PCLPointCloud2& cloud, std::size_t* faces,
                 std::vector<std::vector<std::uint32_t>>* face_lists,
                 const std::atomic<bool>* cancel) {
  Input in;
  Header h;
  if (std::string e = openWithHeader(path, in, h, readHeader); !e.empty()) return e;
  const bool ascii = h.format == Format::Ascii;

  int vertex = -1, grid = -1, camera = -1, face = -1;
  for (int i = 0; i < static_cast<int>(h.elements.size()); ++i) {
    const std::string& name = h.elements[i].name;
    if (name == "vertex") vertex = i;
    if (name == "range_grid") grid = i;
    if (name == "camera") camera = i;
    if (name == "face") {
      face = i;
      if (faces) *faces = static_cast<std::size_t>(h.elements[i].count);
    }
  }
  if (vertex < 0) return problem(path, "the header has no vertex element");
  const Element& vert = h.elements[vertex];
  constexpr std::uint64_t kMax32 = std::numeric_limits<std::uint32_t>::max();
  if (vert.count > kMax32)
    return problem(path, "element vertex declares " + std::to_string(vert.count) +
                             " vertices, more than a point cloud can hold");

  // Every element must fit in what is left of the file before anything is allocated.
  const std::uint64_t available = in.remaining();
  const std::uint64_t slack = ascii ? 1 : 0; // the last text value may lack its newline
  const std::uint64_t vertex_bytes = minimumBytes(vert, ascii);
  if (vertex_bytes > available + slack) {
    const std::uint64_t each = vert.count ? vertex_bytes / vert.count : 0;
    return problem(
        path, "header declares " + std::to_string(vert.count) + " vertices (" +
                  (ascii ? std::to_string(each / 2) + " values" : std::to_string(each) + " bytes") +
                  " each) but the file holds only " + std::to_string(available) + " bytes of data");
  }
  std::uint64_t all = 0;
  std::string names;
  for (const auto& e : h.elements) {
    if (!add(all, minimumBytes(e, ascii), all)) all = std::numeric_limits<std::uint64_t>::max();
    names += (names.empty() ? "" : ", ") + printable(e.name) + " " + std::to_string(e.count);
  }
  if (all > available + slack)
    return problem(path, "header's elements (" + printable(names, 200) + ") need at least " +
                             std::to_string(all) + " bytes but the file holds only " +
                             std::to_string(available) + " bytes of data");

  std::vector<Action> actions;
  if (std::string e = vertexLayout(vert, cloud, actions); !e.empty()) return problem(path, e);
  if (grid >= 0) {
    const auto& props = h.elements[grid].properties;
    if (std::none_of(props.begin(), props.end(), [](const Property& p) {
          return p.isList() && (p.name == "vertex_indices" || p.name == "vertex_index");
        }))
      return problem(path, "the range_grid element has no vertex_indices list");
    const std::uint64_t cells = h.elements[grid].count;
    std::uint64_t bytes = 0;
    if (cells > kMax32 || !multiply(cells, cloud.point_step, bytes) ||
        bytes / kMaxGridExpansion > in.size())
      return problem(path, "range_grid of " + std::to_string(cells) + " cells would need far " +
                               "more memory than the file's size justifies");
  }
  if (cancelled(cancel)) return interrupted(path);

  Values values(in, h.format, path);
  std::vector<std::uint32_t> cells;
  bool have_grid = false;
  std::uint64_t cols = h.obj_cols, rows = h.obj_rows;
  const int last = std::max({vertex, grid, camera, face_lists ? face : -1});
  for (int i = 0; i <= last; ++i) {
    const Element& e = h.elements[i];
    // Such an element holds no bytes however large its count; looping over it would only hang.
    if (e.properties.empty()) continue;
    std::string error;
    if (i == vertex) {
      error = readVertices(values, e, actions, cloud, cancel, path);
    } else if (i == grid) {
      error = readRangeGrid(values, e, vert.count, cells, cancel, path);
      have_grid = true;
    } else if (i == face && face_lists) {
      error = readFaces(values, e, vert.count, *face_lists, cancel, path);
    } else if (i == camera) {
      std::uint64_t c = 0, r = 0;
      error = readCamera(values, e, c, r);
      if (c && r) cols = c, rows = r;
    } else {
      error = skipElement(values, in, e, ascii, cancel, path);
    }
    if (!error.empty()) return error;
  }

  std::uint64_t points = vert.count;
  if (have_grid && !cells.empty() && cells.size() != vert.count) {
    // An organized scan: cells without a vertex are invalid points.
    std::vector<std::uint8_t> data(cells.size() * cloud.point_step, 0);
    for (std::size_t c = 0; c < cells.size(); ++c) {
      std::uint8_t* dst = data.data() + c * cloud.point_step;
      if (cells[c] == kNoVertex)
        fillEmptyCell(cloud, dst);
      else if (cloud.point_step > 0)
        std::memcpy(dst, cloud.data.data() + std::size_t{cells[c]} * cloud.point_step,
                    cloud.point_step);
    }
    cloud.data.swap(data);
    points = cells.size();
  }
  // PCL would accept dimensions that disagree with the data and then read past it.
  std::uint64_t grid_points = 0;
  const bool organized = cols && rows && multiply(cols, rows, grid_points) && grid_points == points;
  cloud.width = static_cast<std::uint32_t>(organized ? cols : points);
  cloud.height = static_cast<std::uint32_t>(organized ? rows : 1);
  std::uint64_t row_step = 0;
  if (!multiply(cloud.point_step, cloud.width, row_step) || row_step > kMax32)
    return problem(path, "a row of " + std::to_string(cloud.width) + " points of " +
                             std::to_string(cloud.point_step) + " bytes is larger than 4 GiB");
  cloud.row_step = static_cast<std::uint32_t>(row_step);
  cloud.is_dense = false; // we do not look for NaNs; the engine filters them itself
  return {};
}

} // namespace

namespace {

std::string readGuarded(const std::string& path, pcl::PCLPointCloud2& cloud, std::size_t* faces,
                        std::vector<std::vector<std::uint32_t>>* face_lists,
                        const std::atomic<bool>* cancel) {
  cloud = pcl::PCLPointCloud2();
  if (faces) *faces = 0;
  std::string result;
  try {
    result = read(path, cloud, faces, face_lists, cancel);
  } catch (const std::bad_alloc&) {
    result = problem(path, "not enough memory to read it");
  } catch (const std::exception& e) {
    result = problem(path, reader_detail::printable(e.what(), 200));
  } catch (...) {
    result = problem(path, "unexpected error while reading it");
  }
  if (!result.empty()) {
    cloud = pcl::PCLPointCloud2();
    if (faces) *faces = 0;
    if (face_lists) face_lists->clear();
  }
  return result;
}

} // namespace

std::string openPLYRecords(const std::string& path, PointRecords& records) {
  records = PointRecords();
  Input in;
  Header h;
  if (std::string e = openWithHeader(path, in, h, readHeader); !e.empty()) return e;
  if (h.format != Format::LittleEndian || !hostIsLittleEndian())
    return problem(path, "only binary little-endian PLY can be read in pieces");
  if (h.elements.empty() || h.elements[0].name != "vertex")
    return problem(path, "the vertex element must come first to be read in pieces");
  const Element& vertex = h.elements[0];
  bool found[3] = {false, false, false};
  for (const auto& p : vertex.properties) {
    if (p.isList()) return problem(path, "a vertex list property stops it being read in pieces");
    for (int a = 0; a < 3; ++a)
      if (p.name == std::string(1, static_cast<char>('x' + a))) {
        if (p.type != Field::FLOAT32 && p.type != Field::FLOAT64)
          return problem(path, "vertex property " + p.name + " is not float or double");
        found[a] = true;
        records.offset[a] = static_cast<std::uint32_t>(records.record_bytes);
        records.datatype[a] = p.type;
      }
    records.record_bytes += datatypeSize(p.type);
  }
  if (!found[0] || !found[1] || !found[2])
    return problem(path, "the vertex element lacks x, y or z");
  records.count = vertex.count;
  records.data_offset = in.offset();
  if (minimumBytes(vertex, false) > in.remaining())
    return problem(path, "element vertex declares " + std::to_string(vertex.count) +
                             " vertices, more than the file holds");
  return {};
}

std::string readPLY(const std::string& path, pcl::PCLPointCloud2& cloud, std::size_t* faces,
                    const std::atomic<bool>* cancel) {
  return readGuarded(path, cloud, faces, nullptr, cancel);
}

std::string readPLYMesh(const std::string& path, pcl::PCLPointCloud2& cloud,
                        std::vector<std::vector<std::uint32_t>>& faces,
                        const std::atomic<bool>* cancel) {
  faces.clear();
  std::size_t count = 0;
  return readGuarded(path, cloud, &count, &faces, cancel);
}

} // namespace pcl_ipd_cli
