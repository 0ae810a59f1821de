#include "viewer_options.h"

#include "cli_support.h"

#include <pcl_ipd/engine/triangulate.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

namespace pcl_ipd_viewer {
namespace {

bool endsWithPng(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png";
}

} // namespace

using pcl_ipd_cli::parseDouble;
using pcl_ipd_cli::parseInt;
using pcl_ipd_cli::parseInteger;
using pcl_ipd_cli::parseVector;

std::string keyHelp() {
  return "Keys\n"
         "  space     pause / resume (at the end: replay again)\n"
         "  n, Right  single step: process the next active edge and show it with its\n"
         "            candidates (green: taken, red: tried and rejected, grey: not tried)\n"
         "  + / -     faster / slower (x2)\n"
         "  e, End    jump to the end\n"
         "  r, Home   restart the replay\n"
         "  s         screenshot: pcl_ipd_viewer_NNN.png in the current directory\n"
         "  p         points: unused ones / all / none\n"
         "  f         front (yellow) and boundary edges (magenta) on / off;\n"
         "            on the finished mesh: its boundary loops\n"
         "  c         colouring: growth order / component / quality (min angle)\n"
         "  w         triangle edges on / off\n"
         "  v         reset the view\n"
         "  h         this help\n"
         "  q         quit (mouse and other keys as in pcl_viewer)";
}

void printUsage(std::FILE* out, const char* program) {
  std::fprintf(
      out,
      "Usage: %s input.{pcd,ply} [options]\n"
      "\n"
      "Replays the improved IPD region growing of a point cloud in PCL's 3D viewer: the\n"
      "seed triangle of each component, triangles in growth order, the active front and\n"
      "the boundary edges; when stepping, the edge being processed with its ranked\n"
      "candidates. The finished mesh shows its boundary loops. A PLY file with faces is\n"
      "shown as that mesh with its boundary loops (faces in file order); --grow\n"
      "triangulates its vertices instead.\n"
      "\n"
      "Reconstruction (as pcl_ipd_reconstruct):\n"
      "%s"
      "\n"
      "View:\n"
      "  --color order|component|quality  mesh colouring (default: order)\n"
      "  --points unused|all|off  input points drawn (default: unused)\n"
      "  --no-front            hide the front and boundary edges\n"
      "  --edges               draw triangle edges\n"
      "  --speed <tri/s>       replay speed (default: the whole growth in about 20 s)\n"
      "  --until <n>           replay only the first n triangles (interactive: start there)\n"
      "  --paused              start paused\n"
      "  --view x,y,z          direction from the centre towards the camera (default: 0,0,1)\n"
      "  --size WxH            window and image size in pixels (default: 1024x768)\n"
      "  --grow                triangulate a PLY mesh's vertices instead of showing its faces\n"
      "  --candidates <n>      ranked candidates kept per edge for step mode (default: 16)\n"
      "\n"
      "Images (then the program exits instead of opening a window):\n"
      "  --screenshot <f.png>  the final state (or that of --until) as a PNG\n"
      "  --frames <dir>        dir/frame_00001.png ... one every --every triangles; the last\n"
      "                        is the final state: ceil(triangles / every) frames, at least 1\n"
      "  --every <n>           triangles per frame (default: 1000)\n"
      "  --offscreen           work without a display: renders off screen and, when DISPLAY\n"
      "                        is unset or unusable, starts a private Xvfb (package xvfb)\n"
      "\n"
      "  --keys \"k1 k2 ...\"    press these keys (X keysyms: n, space, e, s, q ...), one per\n"
      "                        frame, once the window is up: scripted demos and tests\n"
      "  -q                    quiet: no report on stdout\n"
      "  -h, --help            print this help and exit\n"
      "\n"
      "%s\n"
      "\n"
      "The window needs an X display (VTK 9.1 draws through X11/GLX; under Wayland via\n"
      "XWayland). Exit status: 0 done, 1 input, output or display error, 2 bad arguments.\n",
      program, pcl_ipd_cli::reconstructionOptionsHelp().c_str(), keyHelp().c_str());
}

Options parseArguments(int argc, char** argv) {
  Options o;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string given = argv[i];
    // Every option takes one dash or two: -size and --size are the same.
    const std::string arg =
        given.size() > 2 && given[0] == '-' && given[1] == '-' ? given.substr(1) : given;
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError{given + " needs a value"};
      return argv[++i];
    };
    if (pcl_ipd_cli::parseReconstructionOption(arg, given, value, o.params)) {
      // shared with pcl_ipd_reconstruct
    } else if (arg == "-grow") {
      o.grow = true;
    } else if (arg == "-color" || arg == "-colour") {
      const std::string c = value();
      if (c == "order")
        o.colouring = Colouring::Order;
      else if (c == "component")
        o.colouring = Colouring::Component;
      else if (c == "quality")
        o.colouring = Colouring::Quality;
      else
        throw UsageError{given + " expects order, component or quality, got '" + c + "'"};
    } else if (arg == "-points") {
      const std::string m = value();
      if (m == "unused")
        o.points = PointsMode::Unused;
      else if (m == "all")
        o.points = PointsMode::All;
      else if (m == "off")
        o.points = PointsMode::Off;
      else
        throw UsageError{given + " expects unused, all or off, got '" + m + "'"};
    } else if (arg == "-no-front") {
      o.front = false;
    } else if (arg == "-edges") {
      o.edges = true;
    } else if (arg == "-speed") {
      o.speed = parseDouble(given, value());
      if (!(o.speed > 0)) throw UsageError{given + " must be positive"};
    } else if (arg == "-until") {
      o.until = parseInteger(given, value());
      if (o.until < 0) throw UsageError{given + " must not be negative"};
    } else if (arg == "-paused") {
      o.paused = true;
    } else if (arg == "-view") {
      const Eigen::Vector3d v = parseVector(given, value());
      o.view = {v.x(), v.y(), v.z()};
    } else if (arg == "-size") {
      const std::string s = value();
      const std::size_t x = s.find_first_of("xX");
      if (x == std::string::npos) throw UsageError{given + " expects WxH, got '" + s + "'"};
      o.width = parseInt(given, s.substr(0, x));
      o.height = parseInt(given, s.substr(x + 1));
      if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
        throw UsageError{given + " must be between 16x16 and 8192x8192, got '" + s + "'"};
    } else if (arg == "-candidates") {
      const long long n = parseInteger(given, value());
      if (n < 0 || n > 1000) throw UsageError{given + " must be in [0, 1000]"};
      o.max_candidates = static_cast<std::size_t>(n);
    } else if (arg == "-offscreen") {
      o.offscreen = true;
    } else if (arg == "-screenshot") {
      o.screenshot = value();
      if (!endsWithPng(o.screenshot))
        throw UsageError{given + " writes PNG: the file name must end in .png"};
    } else if (arg == "-frames") {
      o.frames = value();
      if (o.frames.empty()) throw UsageError{given + " needs a directory"};
    } else if (arg == "-every") {
      o.every = parseInteger(given, value());
      if (o.every < 1) throw UsageError{given + " must be at least 1"};
    } else if (arg == "-keys") {
      std::istringstream in(value());
      for (std::string k; in >> k;) o.keys.push_back(k);
    } else if (arg == "-q") {
      o.quiet = true;
    } else if (given.size() > 1 && given[0] == '-') {
      throw UsageError{"unknown option '" + given + "' (see -h)"};
    } else {
      files.push_back(given);
    }
  }
  if (files.size() != 1)
    throw UsageError{"expected one input file, got " + std::to_string(files.size()) +
                     " file argument(s) (see -h)"};
  o.input = files[0];
  using pcl_ipd_cli::FileFormat;
  const FileFormat in = pcl_ipd_cli::formatFromPath(o.input);
  if (in != FileFormat::PCD && in != FileFormat::PLY)
    throw UsageError{"input '" + o.input + "' must end in .pcd or .ply"};
  if (o.offscreen && !o.batch())
    throw UsageError{"--offscreen has no window to show: add --screenshot or --frames"};
  if (!o.keys.empty() && o.batch())
    throw UsageError{"--keys is for the interactive viewer, not with --screenshot/--frames"};
  const std::string problem = pcl_ipd::validateParameters(o.params);
  if (!problem.empty()) throw UsageError{problem};
  return o;
}

} // namespace pcl_ipd_viewer
