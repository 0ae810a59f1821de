#pragma once
/// \file viewer_options.h
/// \brief Command line of pcl_ipd_viewer: options, their parsing, and the help texts.

#include "cli_options.h"
#include "viewer_scene.h"

#include <pcl_ipd/engine/types.h>

#include <array>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

namespace pcl_ipd_viewer {

struct Options {
  std::string input;
  pcl_ipd::Parameters params;
  bool grow = false; ///< triangulate a PLY mesh's vertices instead of showing its faces
  Colouring colouring = Colouring::Order;
  PointsMode points = PointsMode::Unused;
  bool front = true;
  bool edges = false;
  double speed = 0;     ///< triangles per second; 0: the whole replay in about 20 s
  long long until = -1; ///< replay only this many triangles, -1: all
  bool paused = false;
  std::array<double, 3> view{{0.0, 0.0, 1.0}};
  int width = 1024;
  int height = 768;
  bool offscreen = false;
  std::string screenshot;
  std::string frames;
  long long every = 1000;
  std::vector<std::string> keys; ///< scripted key presses (interactive only)
  std::size_t max_candidates = 16;
  bool quiet = false;
  bool batch() const { return !screenshot.empty() || !frames.empty(); }
};

using pcl_ipd_cli::UsageError;

Options parseArguments(int argc, char** argv);

/// The key list, as shown by the help overlay (key h) and by --help.
std::string keyHelp();
void printUsage(std::FILE* out, const char* program);

} // namespace pcl_ipd_viewer
