/// \file pcl_ipd_reconstruct.cpp
/// \brief Command-line triangulation of a PCD or PLY point cloud by the improved IPD engine.

#include "cli_options.h"
#include "cli_support.h"
#include "tiled_reconstruct.h"

#include <pcl_ipd/engine/organized.h>
#include <pcl_ipd/engine/reconstruct.h>

#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

using pcl::console::print_error;
using pcl::console::print_info;
using pcl::console::print_value;
using pcl::console::print_warn;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

constexpr double kDegree = M_PI / 180.0;

// Set from the signal handler, so it must be lock-free to be async-signal-safe.
std::atomic<bool> g_interrupted{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free, "interrupt flag must be lock-free");
static_assert(std::atomic<int>::is_always_lock_free, "signal number must be lock-free");

/// The first SIGINT or SIGTERM asks the run to stop at whatever stage it is, reading included
/// (a partial mesh is written once triangulation has started). Both signals then get their
/// default action back (sigaction is async-signal-safe), so a second one of either kind ends
/// the program at once, the usual way.
void onInterrupt(int sig) {
  g_signal.store(sig);
  g_interrupted.store(true);
  struct sigaction fallback {};
  fallback.sa_handler = SIG_DFL;
  sigemptyset(&fallback.sa_mask);
  sigaction(SIGINT, &fallback, nullptr);
  sigaction(SIGTERM, &fallback, nullptr);
}

void installInterruptHandler() {
  struct sigaction action {};
  action.sa_handler = onInterrupt;
  sigemptyset(&action.sa_mask);
  sigaddset(&action.sa_mask, SIGINT); // one handler at a time: the first signal's number wins
  sigaddset(&action.sa_mask, SIGTERM);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

/// 128 + the signal, as shells report it: 130 for Ctrl-C, 143 for SIGTERM.
int interruptedExitCode() {
  const int sig = g_signal.load();
  return 128 + (sig > 0 ? sig : SIGINT);
}

const char* energyName(pcl_ipd::EnergyMode mode) {
  return mode == pcl_ipd::EnergyMode::HalfAngle ? "half" : "literal";
}

struct Options {
  std::string input;
  std::string output;
  pcl_ipd::Parameters params;
  /// Scans meshed in turn after the input, each with the file of its pose (may be empty).
  std::vector<std::pair<std::string, std::string>> adds;
  int slices = 0;               ///< > 1: the input cut into this many slices, meshed in turn
  bool compare = false;         ///< time a full run on the same points after every step too
  std::uint64_t max_memory = 0; ///< > 0: mesh in tiles within this many bytes
  bool has_viewpoint = false;   ///< -viewpoint: the sensor's origin, overriding the file's
  bool sensor = false;          ///< -sensor: unorganized too is one scan, seen from there
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  bool ascii = false;
  bool json = false;
  bool quiet = false;
  bool force_progress = false;
};

void printUsage(std::FILE* out, const char* program) {
  std::fprintf(
      out,
      "Usage: %s input.{pcd,ply} output.{ply,obj,vtk} [options]\n"
      "\n"
      "Triangulates an unorganized point cloud by improved IPD region growing, or an\n"
      "organized one (an RGB-D frame or range image in a PCD file) on its pixel grid.\n"
      "The mesh keeps every point and field of the input cloud; its faces index those\n"
      "points. A PLY mesh is read for its vertices only.\n"
      "\n"
      "Options:\n"
      "%s"
      "  -viewpoint x,y,z      the sensor's origin (default: the PCD's VIEWPOINT, else\n"
      "                        0,0,0); organized clouds are seen from it, and an\n"
      "                        unorganized one is taken for one scan from there: its\n"
      "                        seeds face it and no triangle is a back face to it\n"
      "  -sensor               an unorganized cloud is one scan from the PCD's VIEWPOINT;\n"
      "                        with -add, each scan from its own file's VIEWPOINT\n"
      "                        (moved by its pose). Points with vp_x, vp_y, vp_z fields\n"
      "                        are always seen from those, each from its own\n"
      "  -ascii                write ASCII instead of binary PLY (OBJ is always text,"
      " VTK binary)\n"
      "  -json                 print the report as one JSON object on stdout\n"
      "  -progress             show the progress bar even if stderr is not a terminal\n"
      "  -q                    quiet: no progress bar\n"
      "  -h, --help            print this help and exit\n"
      "\n"
      "Sequences (a growing mesh: each step appends points and resumes growth from the\n"
      "mesh so far, which stays as it is):\n"
      "  -add scan.{pcd,ply}[,pose.txt]\n"
      "                        after the input, mesh this scan too (repeatable); the\n"
      "                        pose is a 4x4 matrix taking the scan into the input's\n"
      "                        frame; the scan must have the input's fields\n"
      "  -slices <n>           mesh the input in n slices along its longest axis, in turn\n"
      "  -compare              after every step, also time one run on all its points\n"
      "\n"
      "Clouds larger than memory:\n"
      "  -max_memory <size>    stay within this much memory (2G, 512M): mesh the cloud in\n"
      "                        slabs, in turn, each resumed from the one before, and\n"
      "                        stream the mesh out (binary PCD or little-endian PLY in,\n"
      "                        binary PLY of x, y, z and faces out); --max-memory too\n"
      "\n"
      "Exit status: 0 done, 1 input/output error, 2 bad arguments,\n"
      "130 / 143 interrupted by SIGINT (Ctrl-C) / SIGTERM, at any stage (a partial mesh\n"
      "is written once triangulation has started; a second signal ends at once).\n",
      program, pcl_ipd_cli::reconstructionOptionsHelp().c_str());
}

// --- argument parsing -------------------------------------------------------------------------

using pcl_ipd_cli::UsageError;

Options parseArguments(int argc, char** argv) {
  Options o;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError{arg + " needs a value"};
      return argv[++i];
    };
    if (pcl_ipd_cli::parseReconstructionOption(arg, arg, value, o.params)) {
      // shared with pcl_ipd_viewer
    } else if (arg == "-ascii") {
      o.ascii = true;
    } else if (arg == "-json") {
      o.json = true;
    } else if (arg == "-progress") {
      o.force_progress = true;
    } else if (arg == "-q") {
      o.quiet = true;
    } else if (arg == "-add") {
      const std::string v = value();
      const std::size_t comma = v.find(',');
      o.adds.emplace_back(v.substr(0, comma),
                          comma == std::string::npos ? std::string() : v.substr(comma + 1));
      const auto f = pcl_ipd_cli::formatFromPath(o.adds.back().first);
      if (f != pcl_ipd_cli::FileFormat::PCD && f != pcl_ipd_cli::FileFormat::PLY)
        throw UsageError{"-add: scan '" + o.adds.back().first + "' must end in .pcd or .ply"};
    } else if (arg == "-slices") {
      o.slices = pcl_ipd_cli::parseInt(arg, value());
      if (o.slices < 2 || o.slices > 1000) throw UsageError{"-slices must be in [2, 1000]"};
    } else if (arg == "-compare") {
      o.compare = true;
    } else if (arg == "-sensor") {
      o.sensor = true;
    } else if (arg == "-viewpoint") {
      o.viewpoint = pcl_ipd_cli::parseVector(arg, value(), false);
      o.has_viewpoint = true;
    } else if (arg == "-max_memory" || arg == "--max-memory") {
      o.max_memory = pcl_ipd_cli::parseByteSize(arg, value());
    } else if (arg.size() > 1 && arg[0] == '-') {
      throw UsageError{"unknown option '" + arg + "' (see -h)"};
    } else {
      files.push_back(arg);
    }
  }
  if (files.size() != 2)
    throw UsageError{"expected an input and an output file, got " + std::to_string(files.size()) +
                     " file argument(s) (see -h)"};
  o.input = files[0];
  o.output = files[1];
  if (o.slices > 0 && !o.adds.empty()) throw UsageError{"-slices and -add do not mix"};
  if (o.max_memory > 0 && (o.slices > 0 || !o.adds.empty()))
    throw UsageError{"-max_memory and -add or -slices do not mix"};
  if (o.max_memory > 0 &&
      (o.ascii || pcl_ipd_cli::formatFromPath(o.output) != pcl_ipd_cli::FileFormat::PLY))
    throw UsageError{"-max_memory writes binary PLY only (output .ply, no -ascii)"};
  if (o.compare && o.slices == 0 && o.adds.empty())
    throw UsageError{"-compare needs a sequence (-add or -slices)"};

  using pcl_ipd_cli::FileFormat;
  const FileFormat in = pcl_ipd_cli::formatFromPath(o.input);
  if (in != FileFormat::PCD && in != FileFormat::PLY)
    throw UsageError{"input '" + o.input + "' must end in .pcd or .ply"};
  if (pcl_ipd_cli::formatFromPath(o.output) == FileFormat::Unknown ||
      pcl_ipd_cli::formatFromPath(o.output) == FileFormat::PCD)
    throw UsageError{"output '" + o.output + "' must end in .ply, .obj or .vtk"};

  return o;
}

// --- progress ---------------------------------------------------------------------------------

/// Draws a one-line progress bar on stderr and turns Ctrl-C into cancellation.
class ProgressBar {
public:
  explicit ProgressBar(bool draw) : draw_(draw), start_(Clock::now()) {}

  bool update(const pcl_ipd::Progress& p) {
    if (g_interrupted.load()) return false;
    if (!draw_) return true;
    // The library may report from worker threads; only one of them needs to draw.
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return true;
    last_ = p;
    stage_ = p.stage ? p.stage : "";
    const auto now = Clock::now();
    if (stage_ != drawn_stage_ || now - last_draw_ >= std::chrono::milliseconds(100)) {
      render(now);
      last_draw_ = now;
    }
    return !g_interrupted.load();
  }

  /// Ends the line so that whatever follows starts in column 0.
  void finish() {
    if (!draw_ || width_ == 0) return;
    render(Clock::now());
    std::fputc('\n', stderr);
    std::fflush(stderr);
  }

private:
  using Clock = std::chrono::steady_clock;

  void render(Clock::time_point now) {
    constexpr int kBar = 20;
    const double fraction =
        last_.total ? std::min(1.0, static_cast<double>(last_.done) / last_.total) : 0.0;
    const int filled = static_cast<int>(fraction * kBar);
    char bar[kBar + 1];
    for (int i = 0; i < kBar; ++i) bar[i] = i < filled ? '#' : '.';
    bar[kBar] = '\0';
    const double seconds = std::chrono::duration<double>(now - start_).count();
    char line[160];
    int n = std::snprintf(line, sizeof line, "\r%-11s [%s] %3d%%  %zu/%zu pts  %zu tri  %.1f s",
                          stage_.c_str(), bar, static_cast<int>(fraction * 100.0), last_.done,
                          last_.total, last_.triangles, seconds);
    n = std::max(0, std::min(n, static_cast<int>(sizeof line) - 1));
    // Blank out the rest of a longer previous line without relying on ANSI escapes.
    std::fprintf(stderr, "%s%*s", line, std::max(0, width_ - n), "");
    std::fflush(stderr);
    width_ = std::max(width_, n);
    drawn_stage_ = stage_;
  }

  bool draw_;
  Clock::time_point start_;
  Clock::time_point last_draw_{};
  std::mutex mutex_;
  pcl_ipd::Progress last_;
  std::string stage_;
  std::string drawn_stage_;
  int width_ = 0;
};

// --- reconstruction ---------------------------------------------------------------------------

struct Outcome {
  std::vector<pcl::Vertices> polygons;
  pcl_ipd::Result summary;
  std::size_t usable = 0;
  std::size_t used = 0;
  std::size_t loops = 0;
  int components = 0;
  bool cancelled = false;
};

// The engine itself, not pcl::ImprovedIPD<PointT>: PCL's point types hold floats, and a cloud
// stored in doubles (georeferenced LiDAR at UTM offsets) must be meshed on the coordinates that
// are written back, or the written mesh is not the one that was checked.
// The PCL outputs of a run, with the counts the report needs.
Outcome collect(pcl_ipd::Result result) {
  for (const auto& w : result.warnings) print_warn("Warning: %s\n", w.c_str());
  Outcome out;
  out.summary = std::move(result);
  auto& s = out.summary;
  out.polygons.resize(s.triangles.size());
  for (std::size_t t = 0; t < s.triangles.size(); ++t)
    out.polygons[t].vertices.assign(s.triangles[t].begin(), s.triangles[t].end());
  out.cancelled = s.cancelled;
  out.components = s.components;
  out.loops = s.boundary_loops.size();
  for (const pcl_ipd::PointState state : s.states) {
    if (state != pcl_ipd::PointState::None) ++out.usable;
    // Front only occurs in cancelled runs; those points carry triangles too.
    if (state == pcl_ipd::PointState::Boundary || state == pcl_ipd::PointState::Fixed ||
        state == pcl_ipd::PointState::Front)
      ++out.used;
  }
  s.triangles = {};
  s.states = {};
  s.part_ids = {};
  s.boundary_loops = {};
  return out;
}

pcl_ipd::EngineCallbacks barCallbacks(ProgressBar& bar) {
  pcl_ipd::EngineCallbacks callbacks;
  callbacks.progress = [&bar](const pcl_ipd::Progress& p) { return bar.update(p); };
  return callbacks;
}

Outcome reconstruct(const std::vector<Eigen::Vector3d>& points,
                    const std::vector<Eigen::Vector3d>& normals,
                    const std::vector<Eigen::Vector3d>& viewpoints,
                    const pcl_ipd::Parameters& params, ProgressBar& bar,
                    const pcl_ipd::GivenMesh& given = {}) {
  pcl_ipd::Result result =
      pcl_ipd::resumeFromMesh(points, normals, given, params, barCallbacks(bar), {}, viewpoints);
  bar.finish();
  return collect(std::move(result));
}

// An organized cloud on its pixel grid, seen from `pose`. `grown` is set when it is not an image
// seen from there and the parameters allow growing it instead (nothing is made then).
Outcome reconstructGrid(const std::vector<Eigen::Vector3d>& points, int width, int height,
                        const pcl_ipd_cli::Viewpoint& pose, const pcl_ipd::Parameters& params,
                        ProgressBar& bar, bool& grown) {
  pcl_ipd::GridInput grid;
  grid.width = width;
  grid.height = height;
  grid.points = points;
  grid.sensor_origin = Eigen::Vector3d(pose.origin[0], pose.origin[1], pose.origin[2]);
  grid.sensor_orientation = Eigen::Quaterniond(pose.orientation[0], pose.orientation[1],
                                               pose.orientation[2], pose.orientation[3]);
  pcl_ipd::Result result = pcl_ipd::triangulateGrid(grid, params, barCallbacks(bar));
  grown =
      result.projection.empty() && !result.cancelled && params.grid_mode == pcl_ipd::GridMode::Auto;
  if (grown) {
    print_warn("Warning: meshing by region growing, not on the pixel grid: %s\n",
               result.message.c_str());
    return {};
  }
  bar.finish();
  return collect(std::move(result));
}

// --- report -----------------------------------------------------------------------------------

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
    case '"':
      out += "\\\"";
      break;
    case '\\':
      out += "\\\\";
      break;
    case '\n':
      out += "\\n";
      break;
    case '\r':
      out += "\\r";
      break;
    case '\t':
      out += "\\t";
      break;
    default:
      if (c < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", c);
        out += buf;
      } else {
        out += ch;
      }
    }
  }
  return out + "\"";
}

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null"; // JSON has no NaN or infinity
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

struct Report {
  std::string input;
  std::string input_format;
  std::size_t input_faces = 0;
  std::string output;
  std::string output_format;
  std::string precision;           ///< "double" or "float": the coordinates meshed and written
  std::string normals;             ///< "none", "used" or "ignored"
  std::string viewpoints = "none"; ///< what the triangles were turned to face
  std::size_t points_total = 0;
  std::size_t points_finite = 0;
  std::vector<std::string> dropped_fields;
  double load_seconds = 0;
  double write_seconds = 0;
  double total_seconds = 0;
  bool interrupted = false;
};

struct Step {
  std::size_t points = 0; ///< in the cloud at this step
  std::size_t added = 0;
  double seconds = 0;      ///< the resumed run
  double full_seconds = 0; ///< one run on the same points (-compare), else 0
  std::size_t triangles = 0, loops = 0, full_loops = 0;
  int components = 0, full_components = 0;
  long genus = 0, full_genus = 0;
};

void printJson(const Report& r, const Outcome& o, const pcl_ipd::Parameters& p,
               const std::vector<Step>& steps) {
  const auto& t = o.summary.times;
  const double used_pct = o.usable ? 100.0 * o.used / o.usable : 0.0;
  std::string s;
  auto add = [&s](const char* name, const std::string& value) {
    s += s.empty() ? "{\"" : ",\"";
    s += name;
    s += "\":";
    s += value;
  };
  auto count = [](std::size_t n) { return std::to_string(n); };

  std::string params = "{\"k\":" + std::to_string(p.k_nearest);
  params += ",\"theta_deg\":" + jsonNumber(p.theta / kDegree);
  params += ",\"energy\":" + jsonString(energyName(p.energy));
  params += ",\"min_angle_deg\":" + jsonNumber(p.min_triangle_angle / kDegree);
  params += ",\"max_normal_dev_deg\":" + jsonNumber(p.max_normal_deviation / kDegree);
  params += ",\"preferred_max_fold_deg\":" + jsonNumber(p.preferred_max_fold / kDegree);
  params += ",\"max_surface_dev_deg\":" + jsonNumber(p.max_surface_deviation / kDegree);
  params += ",\"retry\":" + std::to_string(p.retry_passes);
  params += ",\"max_hole\":" + std::to_string(p.max_hole_edges);
  params += ",\"min_tunnel\":" + std::to_string(p.min_tunnel_edges);
  params += ",\"up\":[" + jsonNumber(p.up.x()) + "," + jsonNumber(p.up.y()) + "," +
            jsonNumber(p.up.z()) + "]";
  params += std::string(",\"use_input_normals\":") + (p.use_input_normals ? "true" : "false");
  params += ",\"block_points\":" + std::to_string(p.block_points);
  if (p.use_viewpoint)
    params += ",\"viewpoint\":[" + jsonNumber(p.viewpoint.x()) + "," + jsonNumber(p.viewpoint.y()) +
              "," + jsonNumber(p.viewpoint.z()) + "]";
  params += ",\"grid\":" + jsonString(p.grid_mode == pcl_ipd::GridMode::Auto     ? "auto"
                                      : p.grid_mode == pcl_ipd::GridMode::Always ? "always"
                                                                                 : "never");
  params += ",\"view_angle_deg\":" + jsonNumber(p.min_view_angle / kDegree);
  params += ",\"depth_jump\":" + jsonNumber(p.max_depth_jump);
  params += ",\"max_edge\":[" + jsonNumber(p.max_edge_length[0]) + "," +
            jsonNumber(p.max_edge_length[1]) + "," + jsonNumber(p.max_edge_length[2]) + "]";
  params += "}";

  std::string times = "{\"load\":" + jsonNumber(r.load_seconds);
  times += ",\"neighbours\":" + jsonNumber(t.neighbours);
  times += ",\"preparation\":" + jsonNumber(t.preparation);
  times += ",\"growth\":" + jsonNumber(t.growth);
  times += ",\"holes\":" + jsonNumber(t.holes);
  times += ",\"output\":" + jsonNumber(t.output);
  times += ",\"write\":" + jsonNumber(r.write_seconds);
  times += ",\"total\":" + jsonNumber(r.total_seconds);
  times += "}";

  std::string dropped = "[";
  for (std::size_t i = 0; i < r.dropped_fields.size(); ++i)
    dropped += (i ? "," : "") + jsonString(r.dropped_fields[i]);
  dropped += "]";

  add("input", jsonString(r.input));
  add("input_format", jsonString(r.input_format));
  add("input_faces", count(r.input_faces));
  add("output", jsonString(r.output));
  add("output_format", jsonString(r.output_format));
  add("precision", jsonString(r.precision));
  add("normals", jsonString(r.normals));
  add("viewpoints", jsonString(r.viewpoints));
  add("parameters", params);
  add("points_total", count(r.points_total));
  add("points_finite", count(r.points_finite));
  add("points_usable", count(o.usable));
  add("triangles", count(o.polygons.size()));
  add("points_used", count(o.used));
  add("points_used_percent", jsonNumber(used_pct));
  add("components", std::to_string(o.components));
  add("blocks", std::to_string(o.summary.blocks));
  add("method", jsonString(o.summary.method));
  if (o.summary.method == "grid") {
    add("projection", jsonString(o.summary.projection));
    add("off_grid", count(o.summary.off_grid));
  }
  add("boundary_loops", count(o.loops));
  add("duplicates", count(o.summary.duplicates));
  add("holes_filled", count(o.summary.holes_filled));
  add("mean_spacing", jsonNumber(o.summary.mean_spacing));
  add("times", times);
  add("dropped_fields", dropped);
  add("message", jsonString(o.summary.message));
  add("cancelled", (o.cancelled || r.interrupted) ? "true" : "false");
  if (!steps.empty()) {
    std::string seq = "[";
    for (const Step& st : steps) {
      if (seq.size() > 1) seq += ",";
      seq += "{\"points\":" + count(st.points) + ",\"added\":" + count(st.added) +
             ",\"seconds\":" + jsonNumber(st.seconds) + ",\"triangles\":" + count(st.triangles) +
             ",\"boundary_loops\":" + count(st.loops) +
             ",\"components\":" + std::to_string(st.components) +
             ",\"genus\":" + std::to_string(st.genus);
      if (st.full_seconds > 0)
        seq += ",\"one_run\":{\"seconds\":" + jsonNumber(st.full_seconds) +
               ",\"boundary_loops\":" + count(st.full_loops) +
               ",\"components\":" + std::to_string(st.full_components) +
               ",\"genus\":" + std::to_string(st.full_genus) + "}";
      seq += "}";
    }
    add("sequence", seq + "]");
  }
  s += "}\n";
  std::fputs(s.c_str(), stdout);
}

void printText(const Report& r, const Outcome& o) {
  const auto& t = o.summary.times;
  std::printf("Input:           %s (%s", r.input.c_str(), r.input_format.c_str());
  if (r.input_faces) std::printf(" mesh, %zu faces ignored", r.input_faces);
  std::printf(")\n");
  std::printf("Output:          %s (%s)\n", r.output.c_str(), r.output_format.c_str());
  if (!r.dropped_fields.empty()) {
    std::printf("Not stored:      ");
    for (const auto& f : r.dropped_fields) std::printf("%s ", f.c_str());
    std::printf("(the format has no place for them)\n");
  }
  std::printf("Points:          %zu total, %zu finite, %zu usable\n", r.points_total,
              r.points_finite, o.usable);
  std::printf("Coordinates:     %s\n", r.precision.c_str());
  std::printf("Normals:         %s\n", r.normals.c_str());
  std::printf("Facing:          %s\n", r.viewpoints.c_str());
  std::printf("Triangles:       %zu\n", o.polygons.size());
  std::printf("Points used:     %zu (%.2f %% of usable)\n", o.used,
              o.usable ? 100.0 * o.used / o.usable : 0.0);
  if (o.summary.method == "grid")
    std::printf("Method:          grid (%s image, %zu points off the grid)\n",
                o.summary.projection.c_str(), o.summary.off_grid);
  else
    std::printf("Method:          growth (k nearest neighbours)\n");
  std::printf("Components:      %d\n", o.components);
  if (o.summary.blocks > 1)
    std::printf("Blocks:          %d, grown on their own and joined\n", o.summary.blocks);
  std::printf("Boundary loops:  %zu\n", o.loops);
  std::printf("Duplicates:      %zu dropped\n", o.summary.duplicates);
  std::printf("Holes filled:    %zu\n", o.summary.holes_filled);
  std::printf("Mean spacing:    %g\n", o.summary.mean_spacing);
  std::printf("Time [s]:        load %.3f | neighbours %.3f | preparation %.3f | growth %.3f\n"
              "                 holes %.3f | output %.3f | write %.3f | total %.3f\n",
              r.load_seconds, t.neighbours, t.preparation, t.growth, t.holes, t.output,
              r.write_seconds, r.total_seconds);
  if (!o.summary.message.empty()) std::printf("Message:         %s\n", o.summary.message.c_str());
  if (o.cancelled || r.interrupted) std::printf("cancelled\n");
}

// --- sequences -------------------------------------------------------------------------------

/// Handles the mesh adds: (2 * components - chi - loops) / 2, chi = V - E + F.
long genusOf(const std::vector<pcl::Vertices>& polygons, std::size_t loops, int components) {
  std::vector<std::uint64_t> edges;
  std::vector<std::uint32_t> vertices;
  for (const auto& poly : polygons)
    for (std::size_t s = 0; s < poly.vertices.size(); ++s) {
      const auto a = static_cast<std::uint64_t>(poly.vertices[s]);
      const auto b = static_cast<std::uint64_t>(poly.vertices[(s + 1) % poly.vertices.size()]);
      edges.push_back(std::min(a, b) << 32 | std::max(a, b));
      vertices.push_back(poly.vertices[s]);
    }
  std::sort(edges.begin(), edges.end());
  std::sort(vertices.begin(), vertices.end());
  const long e = std::unique(edges.begin(), edges.end()) - edges.begin();
  const long v = std::unique(vertices.begin(), vertices.end()) - vertices.begin();
  const long chi = v - e + static_cast<long>(polygons.size());
  return (2L * components - chi - static_cast<long>(loops)) / 2;
}

/// The points of each step: the input's and those of every scan so far, or the slices so far
/// (the others are left out as NaN, so that indices stay those of the cloud).
std::vector<std::vector<char>> sequenceMasks(const Options& o,
                                             const std::vector<Eigen::Vector3d>& points,
                                             const std::vector<std::size_t>& scan_ends) {
  const std::size_t n = points.size();
  std::vector<std::vector<char>> masks;
  if (o.slices > 1) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < n; ++i)
      if (points[i].allFinite()) {
        lo = lo.cwiseMin(points[i]);
        hi = hi.cwiseMax(points[i]);
        order.push_back(i);
      }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return points[a][axis] < points[b][axis];
    });
    std::vector<char> mask(n, 0);
    for (int s = 0; s < o.slices; ++s) {
      const std::size_t from = order.size() * s / o.slices, to = order.size() * (s + 1) / o.slices;
      for (std::size_t k = from; k < to; ++k) mask[order[k]] = 1;
      masks.push_back(mask);
    }
  } else {
    for (const std::size_t end : scan_ends) {
      std::vector<char> mask(n, 0);
      std::fill(mask.begin(), mask.begin() + static_cast<std::ptrdiff_t>(end), 1);
      masks.push_back(std::move(mask));
    }
  }
  return masks;
}

void printSteps(const std::vector<Step>& steps) {
  std::printf("Step  points     added     resumed [s]  triangles  loops  comp.  genus");
  const bool full = !steps.empty() && steps.back().full_seconds > 0;
  if (full) std::printf("  | one run [s]  loops  comp.  genus");
  std::printf("\n");
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const Step& s = steps[k];
    std::printf("%4zu  %-9zu  %-8zu  %11.3f  %9zu  %5zu  %5d  %5ld", k + 1, s.points, s.added,
                s.seconds, s.triangles, s.loops, s.components, s.genus);
    if (full)
      std::printf("  | %11.3f  %5zu  %5d  %5ld", s.full_seconds, s.full_loops, s.full_components,
                  s.full_genus);
    std::printf("\n");
  }
}

/// Fails early, before minutes of work, if the output cannot be created; leaves no file behind.
std::string checkWritable(const std::string& path) {
  std::error_code ec;
  const bool existed = std::filesystem::exists(path, ec);
  {
    std::ofstream probe(path, std::ios::app | std::ios::binary);
    if (!probe) return std::strerror(errno);
  }
  if (!existed) std::filesystem::remove(path, ec);
  return {};
}

// -max_memory: the cloud never in memory whole (tiled_reconstruct.h).
int runTiled(const Options& o) {
  pcl::console::TicToc total;
  total.tic();
  if (o.json) pcl::console::setVerbosityLevel(pcl::console::L_WARN);
  installInterruptHandler();
  const bool draw = !o.quiet && (o.force_progress || isatty(STDERR_FILENO));
  ProgressBar bar(draw);
  pcl_ipd_cli::TiledSettings settings;
  settings.max_memory = o.max_memory;
  settings.params = o.params;
  // Tiles are read as they are needed, so only a viewpoint given here can orient them.
  if (o.has_viewpoint) {
    settings.params.use_viewpoint = true;
    settings.params.viewpoint = o.viewpoint;
  }
  if (o.sensor)
    print_warn("Warning: -sensor is not used with -max_memory (give -viewpoint x,y,z instead)\n");
  settings.progress = [&bar](const pcl_ipd::Progress& p) { return bar.update(p); };
  settings.cancel = &g_interrupted;
  pcl_ipd_cli::TiledReport r;
  const std::string problem = pcl_ipd_cli::reconstructTiled(o.input, o.output, settings, r);
  bar.finish();
  for (const auto& w : r.warnings) print_warn("Warning: %s\n", w.c_str());
  if (!problem.empty()) {
    print_error("%s\n", problem.c_str());
    return g_interrupted.load() ? interruptedExitCode() : kExitFailure;
  }
  const double seconds = total.toc() / 1000.0;
  if (o.json) {
    std::printf("{\"input\": %s, \"output\": %s, \"max_memory\": %llu, \"points_total\": %llu, "
                "\"points_usable\": %llu, \"points_used\": %llu, \"triangles\": %llu, "
                "\"axis\": %d, \"budget_points\": %llu, \"max_loaded\": %llu, "
                "\"cancelled\": %s, \"seconds\": %s, \"tiles\": [",
                jsonString(o.input).c_str(), jsonString(o.output).c_str(),
                static_cast<unsigned long long>(o.max_memory),
                static_cast<unsigned long long>(r.points),
                static_cast<unsigned long long>(r.usable), static_cast<unsigned long long>(r.used),
                static_cast<unsigned long long>(r.triangles), r.axis,
                static_cast<unsigned long long>(r.budget_points),
                static_cast<unsigned long long>(r.max_loaded), r.cancelled ? "true" : "false",
                jsonNumber(seconds).c_str());
    for (std::size_t t = 0; t < r.tiles.size(); ++t) {
      const auto& s = r.tiles[t];
      std::printf("%s{\"loaded\": %llu, \"given\": %llu, \"made\": %llu, \"written\": %llu, "
                  "\"spacing\": %s, \"cut\": %s, \"seconds\": %s}",
                  t ? ", " : "", static_cast<unsigned long long>(s.loaded),
                  static_cast<unsigned long long>(s.given), static_cast<unsigned long long>(s.made),
                  static_cast<unsigned long long>(s.written), jsonNumber(s.spacing).c_str(),
                  jsonNumber(s.cut).c_str(), jsonNumber(s.seconds).c_str());
    }
    std::printf("]}\n");
  } else {
    std::printf("  tile    ends at    points   carried in        made     written   spacing   "
                "time (s)\n");
    for (std::size_t t = 0; t < r.tiles.size(); ++t) {
      const auto& s = r.tiles[t];
      std::printf("  %4zu  %9.4g  %8llu  %11llu  %10llu  %10llu  %8.3g  %9.2f\n", t + 1, s.cut,
                  static_cast<unsigned long long>(s.loaded),
                  static_cast<unsigned long long>(s.given), static_cast<unsigned long long>(s.made),
                  static_cast<unsigned long long>(s.written), s.spacing, s.seconds);
    }
    std::printf("Tiles: %zu across %c, at most %llu points each (limit %llu)\n", r.tiles.size(),
                "xyz"[r.axis], static_cast<unsigned long long>(r.max_loaded),
                static_cast<unsigned long long>(r.budget_points));
    std::printf("Triangles: %llu, points used: %llu of %llu usable (%.2f %%)%s\n",
                static_cast<unsigned long long>(r.triangles),
                static_cast<unsigned long long>(r.used), static_cast<unsigned long long>(r.usable),
                r.usable ? 100.0 * static_cast<double>(r.used) / static_cast<double>(r.usable)
                         : 0.0,
                r.cancelled ? " (cancelled: partial mesh)" : "");
    std::printf("Wrote %s (binary PLY) in %.2f s\n", o.output.c_str(), seconds);
  }
  if (r.cancelled || g_interrupted.load()) return interruptedExitCode();
  return kExitOk;
}

int run(const Options& o) {
  if (o.max_memory > 0) {
    if (const std::string problem = checkWritable(o.output); !problem.empty()) {
      print_error("Cannot write '%s': %s\n", o.output.c_str(), problem.c_str());
      return kExitFailure;
    }
    return runTiled(o);
  }
  pcl::console::TicToc total;
  total.tic();
  // PCL_INFO goes to stdout and would corrupt the JSON document.
  if (o.json) pcl::console::setVerbosityLevel(pcl::console::L_WARN);
  const bool text = !o.json;

  if (const std::string problem = checkWritable(o.output); !problem.empty()) {
    print_error("Cannot write '%s': %s\n", o.output.c_str(), problem.c_str());
    return kExitFailure;
  }

  Report r;
  r.input = o.input;
  r.output = o.output;
  const auto out_format = pcl_ipd_cli::formatFromPath(o.output);
  const bool binary = !o.ascii;
  const char* encoding = out_format == pcl_ipd_cli::FileFormat::OBJ   ? "text "
                         : out_format == pcl_ipd_cli::FileFormat::VTK ? "binary "
                         : binary                                     ? "binary "
                                                                      : "ASCII ";
  r.output_format = encoding + std::string(pcl_ipd_cli::formatName(out_format));

  // --- load
  pcl::console::TicToc timer;
  timer.tic();
  if (text) print_info("Reading %s ... ", o.input.c_str());
  pcl::PCLPointCloud2 cloud;
  pcl_ipd_cli::LoadInfo info;
  installInterruptHandler();
  if (const std::string problem = pcl_ipd_cli::loadCloud(o.input, cloud, &info, &g_interrupted);
      !problem.empty()) {
    if (text) print_info("\n");
    print_error("%s\n", problem.c_str());
    return g_interrupted.load() ? interruptedExitCode() : kExitFailure;
  }
  r.input_format = pcl_ipd_cli::formatName(info.format);
  r.input_faces = info.faces;
  r.points_total = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (r.points_total == 0) {
    if (text) print_info("\n");
    print_error("'%s' contains no points\n", o.input.c_str());
    return kExitFailure;
  }
  const pcl_ipd_cli::FieldLayout layout = pcl_ipd_cli::findFields(cloud);
  if (!layout.hasXYZ()) {
    if (text) print_info("\n");
    print_error("'%s' has no x, y and z fields (it has: %s)\n", o.input.c_str(),
                pcl_ipd_cli::fieldNames(cloud).c_str());
    return kExitFailure;
  }

  // Scans to add go after the input's points, in the input's frame, and so do their sensors.
  std::vector<std::size_t> scan_ends{r.points_total};
  std::vector<Eigen::Vector3d> scan_origins{Eigen::Vector3d(
      info.viewpoint.origin[0], info.viewpoint.origin[1], info.viewpoint.origin[2])};
  for (const auto& [file, pose_file] : o.adds) {
    pcl::PCLPointCloud2 scan;
    pcl_ipd_cli::LoadInfo scan_info;
    std::string problem = pcl_ipd_cli::loadCloud(file, scan, &scan_info, &g_interrupted);
    Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
    if (problem.empty() && !pose_file.empty()) problem = pcl_ipd_cli::readPose(pose_file, pose);
    if (problem.empty() && !pose_file.empty())
      problem = pcl_ipd_cli::transformCloud(scan, pcl_ipd_cli::findFields(scan), pose);
    if (problem.empty()) problem = pcl_ipd_cli::appendCloud(cloud, scan);
    if (!problem.empty()) {
      if (text) print_info("\n");
      print_error("-add %s: %s\n", file.c_str(), problem.c_str());
      return g_interrupted.load() ? interruptedExitCode() : kExitFailure;
    }
    scan_ends.push_back(static_cast<std::size_t>(cloud.width) * cloud.height);
    if (o.sensor && !scan_info.viewpoint.given)
      print_warn("Warning: '%s' has no VIEWPOINT: its sensor is taken at its own origin\n",
                 file.c_str());
    const auto& at = scan_info.viewpoint.origin;
    scan_origins.push_back((pose * Eigen::Vector4d(at[0], at[1], at[2], 1)).head<3>());
  }
  r.points_total = scan_ends.back();

  // With normals the engine can orient seeds by them.
  std::vector<Eigen::Vector3d> points, normals;
  const bool use_normals = layout.hasNormals() && o.params.use_input_normals;
  // What the triangles face, for growth: each point's own sensor (vp_x, vp_y, vp_z; with -sensor
  // and -add, each scan's VIEWPOINT), and for points without one the sensor given on the
  // command line, or with -sensor the input's VIEWPOINT (docs/algorithm.md §6).
  pcl_ipd::Parameters params = o.params;
  std::vector<Eigen::Vector3d> viewpoints;
  std::string own;
  if (layout.hasViewpoints()) {
    pcl_ipd_cli::toViewpoints(cloud, layout, viewpoints);
    own = "each point's vp_x, vp_y, vp_z";
  } else if (o.sensor && !o.adds.empty()) {
    viewpoints.resize(r.points_total);
    for (std::size_t s = 0, begin = 0; s < scan_ends.size(); begin = scan_ends[s++])
      std::fill(viewpoints.begin() + begin, viewpoints.begin() + scan_ends[s], scan_origins[s]);
    own = "each scan's VIEWPOINT";
  }
  if (o.has_viewpoint || (o.sensor && viewpoints.empty()) || (o.sensor && layout.hasViewpoints())) {
    params.use_viewpoint = true;
    params.viewpoint = o.has_viewpoint ? o.viewpoint : scan_origins[0];
  }
  if (params.use_viewpoint)
    r.viewpoints = own.empty() ? pcl_ipd_cli::formatVector(params.viewpoint)
                               : own + ", else " + pcl_ipd_cli::formatVector(params.viewpoint);
  else if (!own.empty())
    r.viewpoints = own;
  pcl_ipd_cli::toPoints(cloud, layout, points, use_normals ? &normals : nullptr);
  r.points_finite = static_cast<std::size_t>(
      std::count_if(points.begin(), points.end(), [](const auto& p) { return p.allFinite(); }));
  r.precision = pcl_ipd_cli::hasDoubleCoordinates(cloud, layout) ? "double" : "float";
  r.normals = !layout.hasNormals() ? "none" : use_normals ? "used" : "ignored";
  r.load_seconds = timer.toc() / 1000.0;
  if (text) {
    print_info("[done, ");
    print_value("%g", r.load_seconds * 1000.0);
    print_info(" ms : ");
    print_value("%zu", r.points_total);
    print_info(" points, fields: %s]\n", pcl_ipd_cli::fieldNames(cloud).c_str());
  }
  if (r.points_finite == 0) {
    print_error("'%s' has no point with finite coordinates\n", o.input.c_str());
    return kExitFailure;
  }

  // --- reconstruct
  const bool draw = !o.quiet && (o.force_progress || isatty(STDERR_FILENO));
  ProgressBar bar(draw);
  if (text) print_info("Triangulating (%s coordinates) ...\n", r.precision.c_str());
  Outcome outcome;
  std::vector<Step> steps;
  if (o.slices > 1 || !o.adds.empty()) {
    // Each step meshes its points resumed from the mesh so far (trusted: this program made it).
    pcl_ipd::GivenMesh mesh;
    mesh.trusted = true;
    std::size_t before = 0;
    for (const std::vector<char>& mask : sequenceMasks(o, points, scan_ends)) {
      std::vector<Eigen::Vector3d> in = points;
      for (std::size_t i = 0; i < in.size(); ++i)
        if (!mask[i]) in[i] = Eigen::Vector3d::Constant(NAN);
      Step step;
      step.points = static_cast<std::size_t>(std::count(mask.begin(), mask.end(), 1));
      step.added = step.points - before;
      before = step.points;
      pcl::console::TicToc clock;
      clock.tic();
      outcome = reconstruct(in, normals, viewpoints, params, bar, mesh);
      step.seconds = clock.toc() / 1000.0;
      step.triangles = outcome.polygons.size();
      step.loops = outcome.loops;
      step.components = outcome.components;
      step.genus = genusOf(outcome.polygons, outcome.loops, outcome.components);
      if (o.compare && !outcome.cancelled && !g_interrupted.load()) {
        clock.tic();
        ProgressBar quiet(false);
        const Outcome full = reconstruct(in, normals, viewpoints, params, quiet);
        step.full_seconds = clock.toc() / 1000.0;
        step.full_loops = full.loops;
        step.full_components = full.components;
        step.full_genus = genusOf(full.polygons, full.loops, full.components);
      }
      steps.push_back(step);
      if (outcome.cancelled || g_interrupted.load() || !outcome.summary.ok) break;
      mesh.triangles.clear();
      for (const auto& poly : outcome.polygons)
        mesh.triangles.push_back({static_cast<int>(poly.vertices[0]),
                                  static_cast<int>(poly.vertices[1]),
                                  static_cast<int>(poly.vertices[2])});
    }
  } else {
    bool grow = true;
    if (cloud.height > 1 && o.params.grid_mode != pcl_ipd::GridMode::Never) {
      pcl_ipd_cli::Viewpoint pose = info.viewpoint;
      if (o.has_viewpoint) std::copy(o.viewpoint.data(), o.viewpoint.data() + 3, pose.origin);
      outcome = reconstructGrid(points, static_cast<int>(cloud.width),
                                static_cast<int>(cloud.height), pose, params, bar, grow);
    }
    if (grow) outcome = reconstruct(points, normals, viewpoints, params, bar);
  }
  points = {};
  normals = {};
  viewpoints = {};
  r.interrupted = g_interrupted.load();
  const bool cancelled = outcome.cancelled || r.interrupted;
  if (!outcome.summary.ok && !cancelled) {
    print_error("'%s': reconstruction failed: %s\n", o.input.c_str(),
                outcome.summary.message.empty() ? "no reason given"
                                                : outcome.summary.message.c_str());
    return kExitFailure;
  }
  if (cancelled)
    print_warn("Interrupted: writing the partial mesh (%zu triangles)\n", outcome.polygons.size());

  // --- write
  timer.tic();
  if (text) print_info("Writing %s ... ", o.output.c_str());
  pcl_ipd_cli::WriteOptions wo;
  wo.binary = binary;
  if (const std::string problem = pcl_ipd_cli::saveMesh(o.output, out_format, cloud,
                                                        outcome.polygons, wo, &r.dropped_fields);
      !problem.empty()) {
    if (text) print_info("\n");
    print_error("%s\n", problem.c_str());
    return kExitFailure;
  }
  r.write_seconds = timer.toc() / 1000.0;
  if (text) {
    print_info("[done, ");
    print_value("%g", r.write_seconds * 1000.0);
    print_info(" ms]\n");
  }
  r.total_seconds = total.toc() / 1000.0;

  if (o.json) {
    printJson(r, outcome, params, steps);
  } else {
    if (!steps.empty()) printSteps(steps);
    printText(r, outcome);
  }
  std::fflush(stdout);
  // A signal that came while writing leaves the file complete, but the caller asked to stop.
  return cancelled || g_interrupted.load() ? interruptedExitCode() : kExitOk;
}

} // namespace

int main(int argc, char** argv) {
  return pcl_ipd_cli::runProgram<Options>(argc, argv, printUsage, parseArguments, run);
}
