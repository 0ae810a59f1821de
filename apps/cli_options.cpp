#include "cli_options.h"

#include <pcl_ipd/engine/triangulate.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>

namespace pcl_ipd_cli {
namespace {

constexpr double kDegree = M_PI / 180.0;

} // namespace

long long parseInteger(const std::string& option, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE)
    throw UsageError{option + " expects an integer, got '" + text + "'"};
  return value;
}

int parseInt(const std::string& option, const std::string& text) {
  const long long v = parseInteger(option, text);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    throw UsageError{option + " expects an integer, got '" + text + "'"};
  return static_cast<int>(v);
}

double parseDouble(const std::string& option, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(value))
    throw UsageError{option + " expects a number, got '" + text + "'"};
  return value;
}

std::uint64_t parseByteSize(const std::string& option, const std::string& text) {
  std::string digits = text;
  std::uint64_t unit = 1;
  if (!digits.empty()) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(digits.back())));
    const int shift = c == 'K' ? 10 : c == 'M' ? 20 : c == 'G' ? 30 : c == 'T' ? 40 : 0;
    if (shift) {
      unit = std::uint64_t{1} << shift;
      digits.pop_back();
    }
  }
  const UsageError bad{option + " expects a size such as 2G or 512M, got '" + text + "'"};
  double v = 0;
  try {
    v = parseDouble(option, digits);
  } catch (const UsageError&) {
    throw bad;
  }
  if (!(v * static_cast<double>(unit) >= 1) || v * static_cast<double>(unit) > 1e18) throw bad;
  return static_cast<std::uint64_t>(v * static_cast<double>(unit));
}

std::string formatVector(const Eigen::Vector3d& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g", v.x(), v.y(), v.z());
  return buf;
}

Eigen::Vector3d parseVector(const std::string& option, const std::string& text, bool nonzero) {
  Eigen::Vector3d v;
  std::size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = text.find(',', start);
    if ((i < 2) != (comma != std::string::npos))
      throw UsageError{option + " expects x,y,z, got '" + text + "'"};
    v[i] =
        parseDouble(option, text.substr(start, comma == std::string::npos ? comma : comma - start));
    start = comma + 1;
  }
  if (nonzero && v.isZero(0)) throw UsageError{option + " must not be the zero vector"};
  return v;
}

double parseDegrees(const std::string& option, const std::string& text, double lo, bool lo_open,
                    double hi, bool hi_open) {
  const double deg = parseDouble(option, text);
  const bool ok = (lo_open ? deg > lo : deg >= lo) && (hi_open ? deg < hi : deg <= hi);
  if (!ok) {
    std::ostringstream range;
    range << option << " must be in " << (lo_open ? '(' : '[') << lo << ", " << hi
          << (hi_open ? ')' : ']') << " degrees";
    throw UsageError{range.str()};
  }
  return deg * kDegree;
}

bool parseReconstructionOption(const std::string& arg, const std::string& given,
                               const std::function<std::string()>& value, pcl_ipd::Parameters& p) {
  if (arg == "-k") {
    p.k_nearest = parseInt(given, value());
  } else if (arg == "-theta") {
    p.theta = parseDegrees(given, value(), 0, false, 90, true);
  } else if (arg == "-energy") {
    const std::string mode = value();
    if (mode == "literal")
      p.energy = pcl_ipd::EnergyMode::Literal;
    else if (mode == "half")
      p.energy = pcl_ipd::EnergyMode::HalfAngle;
    else
      throw UsageError{given + " expects 'literal' or 'half', got '" + mode + "'"};
  } else if (arg == "-min_angle") {
    p.min_triangle_angle = parseDegrees(given, value(), 0, false, 60, true);
  } else if (arg == "-normal_dev") {
    p.max_normal_deviation = parseDegrees(given, value(), 0, true, 180, true);
  } else if (arg == "-pref_fold") {
    p.preferred_max_fold = parseDegrees(given, value(), 0, true, 180, true);
  } else if (arg == "-surface_dev") {
    p.max_surface_deviation = parseDegrees(given, value(), 0, true, 90, false);
  } else if (arg == "-retry") {
    p.retry_passes = parseInt(given, value());
  } else if (arg == "-max_hole") {
    p.max_hole_edges = parseInt(given, value());
  } else if (arg == "-min_tunnel") {
    p.min_tunnel_edges = parseInt(given, value());
  } else if (arg == "-up") {
    p.up = parseVector(given, value());
  } else if (arg == "-no_normals") {
    p.use_input_normals = false;
  } else if (arg == "-block") {
    p.block_points = parseInt(given, value());
  } else if (arg == "-grid") {
    const std::string mode = value();
    if (mode == "auto")
      p.grid_mode = pcl_ipd::GridMode::Auto;
    else if (mode == "always")
      p.grid_mode = pcl_ipd::GridMode::Always;
    else if (mode == "never")
      p.grid_mode = pcl_ipd::GridMode::Never;
    else
      throw UsageError{given + " expects 'auto', 'always' or 'never', got '" + mode + "'"};
  } else if (arg == "-view_angle") {
    p.min_view_angle = parseDegrees(given, value(), 0, false, 90, true);
  } else if (arg == "-depth_jump") {
    p.max_depth_jump = parseDouble(given, value());
  } else if (arg == "-max_edge") {
    // a[,b[,c]]: a + b r + c r^2
    const std::string text = value();
    std::array<double, 3> abc = {0, 0, 0};
    std::size_t start = 0;
    for (int i = 0; i < 3 && start <= text.size(); ++i) {
      const std::size_t comma = text.find(',', start);
      abc[i] = parseDouble(given, text.substr(start, comma == std::string::npos ? std::string::npos
                                                                                : comma - start));
      if (comma == std::string::npos) break;
      if (i == 2) throw UsageError{given + " expects a[,b[,c]], got '" + text + "'"};
      start = comma + 1;
    }
    p.max_edge_length = abc;
  } else {
    return false;
  }
  // The engine's own check, so that the programs accept exactly what the library does.
  if (const std::string bad = pcl_ipd::validateParameters(p); !bad.empty())
    throw UsageError{given + ": " + bad};
  return true;
}

std::string reconstructionOptionsHelp() {
  const pcl_ipd::Parameters d;
  char text[4096];
  std::snprintf(
      text, sizeof(text),
      "  -k <int>              nearest neighbours per point, in [3, %d] (default: %d)\n"
      "  -theta <deg>          opening angle of influence faces F2/F3, in [0, 90) (default: %g)\n"
      "  -energy literal|half  candidate ranking: eq. (8) or its half-angle variant"
      " (default: %s)\n"
      "  -min_angle <deg>      smallest triangle angle ever made, in [0, 60) (default: %g)\n"
      "  -normal_dev <deg>     largest angle between adjacent triangle normals, in (0, 180)"
      " (default: %g)\n"
      "  -pref_fold <deg>      sharper folds are tried only after all smoother candidates,"
      " in (0, 180)\n"
      "                        (default: %g)\n"
      "  -surface_dev <deg>    largest angle between a triangle and the plane fitted to its\n"
      "                        vertices' neighbours, in (0, 90], 90: off (default: %g)\n"
      "  -retry <int>          retry passes over boundary edges, in [0, %d] (default: %d)\n"
      "  -max_hole <edges>     close boundary loops of at most this many edges, in [0, %d],"
      " 0: none\n"
      "                        (default: %d)\n"
      "  -min_tunnel <edges>   handles only between loops of at least this many edges that run\n"
      "                        round a tunnel, >= 3 (default: %d)\n"
      "  -up x,y,z             axis the seed triangles face (default: %g,%g,%g)\n"
      "  -no_normals           ignore input normals when orienting seed triangles"
      " (default: use them)\n"
      "  -block <points>       grow clouds of at least 1.5 times this many points in blocks of\n"
      "                        about this many, in parallel (OMP_NUM_THREADS), 0: one block,\n"
      "                        else >= %d\n"
      "                        (default: %d; the mesh is the same on any number of threads)\n"
      "\n"
      "Organized clouds (height > 1: RGB-D frames, range images):\n"
      "  -grid auto|always|never\n"
      "                        mesh on the pixel grid: when the points lie on it (auto,\n"
      "                        else grow them), or fail if they do not (always), or grow\n"
      "                        (never) (default: auto)\n"
      "  -view_angle <deg>     an edge closer than this to the sensor's ray and longer than\n"
      "                        -depth_jump crosses a depth discontinuity, in [0, 90)\n"
      "                        (default: %g)\n"
      "  -depth_jump <f>       depth steps up to this fraction of the range are surface,\n"
      "                        in [0, 1] (default: %g)\n"
      "  -max_edge a[,b[,c]]   no grid edge longer than a + b r + c r^2 (r: range),\n"
      "                        as OrganizedFastMesh (default: no limit)\n",
      pcl_ipd::kMaxKNearest, d.k_nearest, d.theta / kDegree,
      d.energy == pcl_ipd::EnergyMode::Literal ? "literal" : "half", d.min_triangle_angle / kDegree,
      d.max_normal_deviation / kDegree, d.preferred_max_fold / kDegree,
      d.max_surface_deviation / kDegree, pcl_ipd::kMaxRetryPasses, d.retry_passes,
      pcl_ipd::kMaxHoleEdges, d.max_hole_edges, d.min_tunnel_edges, d.up.x(), d.up.y(), d.up.z(),
      pcl_ipd::kMinBlockPoints, d.block_points, d.min_view_angle / kDegree, d.max_depth_jump);
  return text;
}

} // namespace pcl_ipd_cli
