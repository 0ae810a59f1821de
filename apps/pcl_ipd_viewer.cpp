/// \file pcl_ipd_viewer.cpp
/// \brief Shows the improved IPD growth of a point cloud in PCL's VTK viewer.
///
/// The reconstruction runs first, with a Recorder as its GrowthObserver; the recorded events are
/// then replayed on the GUI thread from the interactor's timer, at any speed, as often as asked.
/// So no thread ever touches VTK but the one that owns it, and the growth costs its usual time.

#include "cli_support.h"
#include "cloud_reader.h"
#include "viewer_display.h"
#include "viewer_events.h"
#include "viewer_options.h"
#include "viewer_scene.h"

#include <pcl_ipd/improved_ipd.h>

#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace pcl_ipd_viewer;
using pcl::console::print_error;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

struct Input {
  std::vector<std::array<float, 3>> positions;
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz;
  pcl::PointCloud<pcl::PointNormal>::Ptr with_normals;
  std::vector<std::vector<int>> faces; ///< a PLY mesh's faces, shown instead of growing
  std::size_t file_faces = 0;
  const char* format = "";
};

std::string load(const Options& o, Input& in) {
  pcl::PCLPointCloud2 cloud;
  pcl_ipd_cli::LoadInfo info;
  if (std::string problem = pcl_ipd_cli::loadCloud(o.input, cloud, &info); !problem.empty())
    return problem;
  in.format = pcl_ipd_cli::formatName(info.format);
  in.file_faces = info.faces;
  if (static_cast<std::size_t>(cloud.width) * cloud.height == 0)
    return "'" + o.input + "' contains no points";
  const pcl_ipd_cli::FieldLayout layout = pcl_ipd_cli::findFields(cloud);
  if (!layout.hasXYZ())
    return "'" + o.input + "' has no x, y and z fields (it has: " + pcl_ipd_cli::fieldNames(cloud) +
           ")";
  in.xyz.reset(new pcl::PointCloud<pcl::PointXYZ>);
  pcl_ipd_cli::toPointCloud(cloud, layout, *in.xyz);
  if (pcl_ipd_cli::countFinite(*in.xyz) == 0)
    return "'" + o.input + "' has no point with finite coordinates";
  in.positions.reserve(in.xyz->size());
  for (const auto& p : in.xyz->points) in.positions.push_back({{p.x, p.y, p.z}});

  if (info.faces > 0 && !o.grow) {
    // loadCloud keeps only the face count; read the faces themselves.
    pcl::PCLPointCloud2 again;
    std::vector<std::vector<std::uint32_t>> faces;
    if (std::string problem = pcl_ipd_cli::readPLYMesh(o.input, again, faces); !problem.empty())
      return problem;
    in.faces.reserve(faces.size());
    for (const auto& face : faces) in.faces.emplace_back(face.begin(), face.end());
  } else if (layout.hasNormals()) {
    in.with_normals.reset(new pcl::PointCloud<pcl::PointNormal>);
    pcl_ipd_cli::toPointCloud(cloud, layout, *in.with_normals);
  }
  return {};
}

struct Growth {
  Recording rec;
  std::vector<pcl::Vertices> polygons;
  pcl_ipd::Result summary;
  double seconds = 0;
};

template <typename PointT>
void grow(const typename pcl::PointCloud<PointT>::ConstPtr& cloud, const Options& o, Growth& out) {
  pcl::ImprovedIPD<PointT> ipd;
  ipd.setParameters(o.params);
  ipd.setInputCloud(cloud);
  const auto recorder = std::make_shared<Recorder>(out.rec, o.max_candidates);
  ipd.setGrowthObserver(recorder);
  const auto start = std::chrono::steady_clock::now();
  ipd.reconstruct(out.polygons);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.summary = ipd.getRunSummary();
}

/// The replayed mesh must be the mesh: the same triangles (as vertex sets) as the output.
bool sameTriangles(std::vector<Tri> a, const std::vector<pcl::Vertices>& polygons) {
  std::vector<Tri> b;
  b.reserve(polygons.size());
  for (const auto& p : polygons) {
    if (p.vertices.size() != 3) return false;
    b.push_back({{static_cast<int>(p.vertices[0]), static_cast<int>(p.vertices[1]),
                  static_cast<int>(p.vertices[2])}});
  }
  for (auto* list : {&a, &b}) {
    for (Tri& t : *list) std::sort(t.begin(), t.end());
    std::sort(list->begin(), list->end());
  }
  return a == b;
}

/// Fails early, before any work, if a file cannot be created; leaves no file behind.
std::string checkWritable(const std::string& path) {
  std::error_code ec;
  const bool existed = std::filesystem::exists(path, ec);
  {
    std::ofstream probe(path, std::ios::app | std::ios::binary);
    if (!probe) return "cannot write '" + path + "': " + std::strerror(errno);
  }
  if (!existed) std::filesystem::remove(path, ec);
  return {};
}

std::string speedText(double s) {
  char buf[32];
  if (s >= 1e6)
    std::snprintf(buf, sizeof buf, "%.1fM", s / 1e6);
  else if (s >= 1e4)
    std::snprintf(buf, sizeof buf, "%.0fk", s / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.0f", s);
  return buf;
}

const char* colouringLabel(Colouring c, bool from_file) {
  return c == Colouring::Component ? "component"
         : c == Colouring::Quality ? "quality (min angle)"
         : from_file               ? "face order"
                                   : "growth order";
}

struct Status {
  const Replay* replay = nullptr;
  std::size_t total_triangles = 0;
  std::size_t points = 0;
  std::size_t loops = 0;
  std::string state;
  std::string timing;
  Colouring colouring = Colouring::Order;
  bool from_file = false;

  std::string text() const {
    const Replay& r = *replay;
    char edges[96];
    if (r.finished())
      std::snprintf(edges, sizeof edges, "boundary loops %zu", loops);
    else
      std::snprintf(edges, sizeof edges, "front %zu  boundary %zu", r.frontSize(),
                    r.boundarySize());
    char line[512];
    std::snprintf(line, sizeof line,
                  "triangles %zu/%zu  points used %zu/%zu  %s  components %d\n%s  %s  "
                  "colour: %s  (h: help)",
                  r.triangles(), total_triangles, r.pointsUsed(), points, edges, r.components(),
                  state.c_str(), timing.c_str(), colouringLabel(colouring, from_file));
    return line;
  }
};

std::string stepText(const Recording& rec, const Replay& r, bool shown) {
  if (!shown || r.lastEdge() < 0) return {};
  return describeEdge(rec.events[static_cast<std::size_t>(r.lastEdge())]);
}

int run(const Options& o) {
  Input in;
  if (const std::string problem = load(o, in); !problem.empty()) {
    print_error("%s\n", problem.c_str());
    return kExitFailure;
  }
  const bool mesh_mode = !in.faces.empty();
  if (!o.quiet) {
    std::printf("Input:           %s (%s%s), %zu points\n", o.input.c_str(), in.format,
                mesh_mode       ? " mesh"
                : in.file_faces ? " mesh, faces ignored"
                                : "",
                in.positions.size());
  }
  if (!o.screenshot.empty())
    if (const std::string problem = checkWritable(o.screenshot); !problem.empty()) {
      print_error("%s\n", problem.c_str());
      return kExitFailure;
    }
  if (!o.frames.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.frames, ec);
    if (ec || !std::filesystem::is_directory(o.frames)) {
      print_error("cannot create the frames directory '%s': %s\n", o.frames.c_str(),
                  ec ? ec.message().c_str() : "not a directory");
      return kExitFailure;
    }
  }

  // Before any VTK window exists: VTK aborts the process when it cannot reach a display.
  PrivateXServer xvfb;
  if (const std::string problem = probeDisplay(); !problem.empty()) {
    if (!o.offscreen) {
      print_error("%s.\nThe viewer window needs an X display. To write images without one, use "
                  "--offscreen with --screenshot or --frames.\n",
                  problem.c_str());
      return kExitFailure;
    }
    if (const std::string failed = xvfb.start(o.width, o.height); !failed.empty()) {
      print_error("--offscreen: %s, and %s.\nInstall Xvfb (Debian: apt-get install xvfb) or run "
                  "under xvfb-run.\n",
                  problem.c_str(), failed.c_str());
      return kExitFailure;
    }
  }

  // --- the events
  Growth g;
  if (mesh_mode) {
    g.rec = recordingFromFaces(in.faces, in.positions.size(), in.positions);
  } else {
    if (!o.quiet) {
      std::printf("Triangulating %zu points (k %d, theta %g deg) ...\n", in.positions.size(),
                  o.params.k_nearest, o.params.theta * 180.0 / M_PI);
      std::fflush(stdout);
    }
    if (in.with_normals)
      grow<pcl::PointNormal>(in.with_normals, o, g);
    else
      grow<pcl::PointXYZ>(in.xyz, o, g);
    if (!g.summary.ok && !g.summary.cancelled) {
      print_error("Reconstruction failed: %s\n",
                  g.summary.message.empty() ? "no reason given" : g.summary.message.c_str());
      return kExitFailure;
    }
    g.rec.finish(in.positions);
  }
  in.xyz.reset();
  in.with_normals.reset();
  const std::size_t total = g.rec.triangles.size();
  std::vector<Tri> final_tris = finalMesh(g.rec, in.positions.size());
  const std::size_t replayed = final_tris.size();
  if (!mesh_mode && !sameTriangles(final_tris, g.polygons))
    pcl::console::print_warn("The recorded events replay %zu triangles that differ from the %zu "
                             "of the mesh: the view may not show the result.\n",
                             replayed, g.polygons.size());
  const BoundaryLoops loops = boundaryLoops(final_tris);
  final_tris = {};
  const std::size_t mesh_triangles = g.polygons.size();
  g.polygons = {}; // the recording has them all

  if (!o.quiet) {
    if (mesh_mode)
      std::printf("Mesh:            %zu faces, %zu triangles, components %d\n", in.faces.size(),
                  total, g.rec.components);
    else
      std::printf("Reconstruction:  %zu triangles, components %d, %.3f s with recording\n",
                  mesh_triangles, g.rec.components, g.seconds);
    std::printf("Events:          %zu recorded, %zu triangles added, %zu removed, %.1f MB\n",
                g.rec.events.size(), total, g.rec.removed,
                (g.rec.events.size() * sizeof(Event) + g.rec.candidates.size() * sizeof(int) +
                 total * sizeof(TriangleInfo)) /
                    1e6);
    std::printf("Boundary loops:  %zu (%zu boundary edges, %zu non-manifold edges)\n",
                loops.loops.size(), loops.boundary_edges, loops.nonmanifold_edges);
    std::fflush(stdout);
  }

  // --- the view
  SceneOptions so;
  so.width = o.width;
  so.height = o.height;
  so.offscreen = o.batch();
  so.colouring = o.colouring;
  so.points = o.points;
  so.front = o.front;
  so.edges = o.edges;
  so.view = o.view;
  so.title = "pcl_ipd_viewer: " + o.input;
  so.help = keyHelp();
  {
    const std::string name = std::filesystem::path(o.input).filename().string();
    char note[256];
    if (mesh_mode)
      std::snprintf(note, sizeof note, "%s: mesh from file, %zu boundary loops", name.c_str(),
                    loops.loops.size());
    else
      std::snprintf(note, sizeof note, "%s: k %d, theta %.0f deg", name.c_str(), o.params.k_nearest,
                    o.params.theta * 180.0 / M_PI);
    so.legend_note = note;
  }
  so.from_file = mesh_mode;
  Scene scene(in.positions, g.rec, so);
  Replay replay(g.rec, in.positions.size());
  const std::size_t limit =
      o.until < 0 ? total : std::min<std::size_t>(total, static_cast<std::size_t>(o.until));
  const bool has_edges = std::any_of(g.rec.events.begin(), g.rec.events.end(),
                                     [](const Event& e) { return e.type == EventType::Edge; });
  Status status;
  status.replay = &replay;
  status.total_triangles = replayed;
  status.points = in.positions.size();
  status.loops = loops.loops.size();
  status.from_file = mesh_mode;
  char timing[128];
  std::snprintf(timing, sizeof timing, mesh_mode ? "mesh read from file" : "growth took %.2f s",
                g.seconds);

  const auto advanceTo = [&](std::size_t triangles) {
    replay.applyTriangles(triangles);
    if (triangles >= total) replay.applyAll();
  };
  const auto show = [&](const std::string& state) {
    const bool step = !replay.finished();
    scene.sync(replay, step);
    status.state = state;
    status.timing = timing;
    status.colouring = scene.colouring();
    scene.setStatus(status.text());
    scene.setStepText(stepText(g.rec, replay, step));
  };

  if (o.batch()) {
    if (!o.frames.empty()) {
      const std::size_t every = static_cast<std::size_t>(o.every);
      const std::size_t frames = std::max<std::size_t>(1, (limit + every - 1) / every);
      for (std::size_t f = 1; f <= frames; ++f) {
        advanceTo(f == frames ? limit : f * every);
        show(replay.finished() ? "done"
                               : "frame " + std::to_string(f) + "/" + std::to_string(frames));
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05zu.png", f);
        const std::string path = (std::filesystem::path(o.frames) / name).string();
        if (const std::string problem = scene.writePNG(path); !problem.empty()) {
          print_error("%s\n", problem.c_str());
          return kExitFailure;
        }
      }
      if (!o.quiet)
        std::printf("Frames:          %zu in %s (every %lld triangles, %dx%d)\n", frames,
                    o.frames.c_str(), o.every, o.width, o.height);
    }
    if (!o.screenshot.empty()) {
      advanceTo(limit);
      show(replay.finished() ? "done" : "paused");
      if (const std::string problem = scene.writePNG(o.screenshot); !problem.empty()) {
        print_error("%s\n", problem.c_str());
        return kExitFailure;
      }
      if (!o.quiet)
        std::printf("Screenshot:      %s (%dx%d)\n", o.screenshot.c_str(), o.width, o.height);
    }
    return kExitOk;
  }

  // --- interactive
  double speed = o.speed > 0 ? o.speed : std::max(10.0, total / 20.0);
  bool playing = !o.paused && !mesh_mode && o.until < 0;
  if (o.until >= 0)
    advanceTo(limit);
  else if (mesh_mode)
    replay.applyAll(); // a mesh from a file opens finished; r replays its faces

  double elapsed = 0, budget = 0;
  auto last = std::chrono::steady_clock::now();
  std::size_t next_key = 0;
  int shots = 0;
  std::string flash;

  const auto refresh = [&] {
    char t[160];
    std::snprintf(t, sizeof t, "replay %.1f s  speed %s tri/s  %s", elapsed,
                  speedText(speed).c_str(), timing);
    const std::string state = replay.finished() ? "done" : playing ? "playing" : "paused";
    const bool step = !playing && !replay.finished();
    scene.sync(replay, step);
    status.state = state;
    status.timing = t;
    status.colouring = scene.colouring();
    scene.setStatus(status.text());
    scene.setStepText(flash.empty() ? stepText(g.rec, replay, step) : flash);
  };
  const auto restart = [&] {
    replay.reset();
    scene.restart();
    elapsed = budget = 0;
  };
  const auto key = [&](const std::string& sym, bool act) -> bool {
    static const char* const handled[] = {"space",  "n",     "right",      "plus",        "equal",
                                          "kp_add", "minus", "underscore", "kp_subtract", "e",
                                          "end",    "r",     "home",       "s",           "p",
                                          "f",      "c",     "w",          "v",           "h"};
    std::string lower = sym;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (std::none_of(std::begin(handled), std::end(handled),
                     [&](const char* h) { return lower == h; }))
      return false;
    if (!act) return true;
    flash.clear();
    if (lower == "space") {
      if (replay.finished()) {
        restart();
        playing = true;
      } else {
        playing = !playing;
      }
    } else if (lower == "n" || lower == "right") {
      playing = false;
      if (has_edges)
        replay.step();
      else
        replay.applyTriangles(replay.triangleEvents() + 1);
    } else if (lower == "plus" || lower == "equal" || lower == "kp_add") {
      speed = std::min(speed * 2, 1e8);
    } else if (lower == "minus" || lower == "underscore" || lower == "kp_subtract") {
      speed = std::max(speed / 2, 0.5);
    } else if (lower == "e" || lower == "end") {
      replay.applyAll();
      playing = false;
    } else if (lower == "r" || lower == "home") {
      restart();
      playing = true;
    } else if (lower == "s") {
      std::string path;
      do {
        char name[64];
        std::snprintf(name, sizeof name, "pcl_ipd_viewer_%03d.png", ++shots);
        path = name;
      } while (std::filesystem::exists(path));
      refresh();
      const std::string problem = scene.writePNG(path);
      flash = problem.empty() ? "saved " + path : problem;
      std::printf("%s\n", flash.c_str());
      std::fflush(stdout);
    } else if (lower == "p") {
      scene.cyclePoints();
    } else if (lower == "f") {
      scene.toggleFront();
    } else if (lower == "c") {
      const Colouring c = scene.colouring();
      scene.setColouring(c == Colouring::Order       ? Colouring::Component
                         : c == Colouring::Component ? Colouring::Quality
                                                     : Colouring::Order);
    } else if (lower == "w") {
      scene.toggleEdges();
    } else if (lower == "v") {
      scene.resetView();
    } else if (lower == "h") {
      scene.toggleHelp();
    }
    refresh();
    scene.render();
    return true;
  };
  const auto tick = [&]() -> bool {
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::min(0.25, std::chrono::duration<double>(now - last).count());
    last = now;
    if (next_key < o.keys.size()) scene.injectKey(o.keys[next_key++]); // renders itself
    if (!playing || replay.finished()) return false;
    elapsed += dt;
    budget += speed * dt;
    const double whole = std::floor(budget);
    if (whole >= 1) {
      budget -= whole;
      const double target = static_cast<double>(replay.triangleEvents()) + whole;
      advanceTo(target >= static_cast<double>(total) ? total : static_cast<std::size_t>(target));
    }
    if (replay.finished()) playing = false;
    refresh();
    return true;
  };
  refresh();
  scene.run(16, tick, key);
  return kExitOk;
}

} // namespace

int main(int argc, char** argv) {
  return pcl_ipd_cli::runProgram<Options>(argc, argv, printUsage, parseArguments, run);
}
