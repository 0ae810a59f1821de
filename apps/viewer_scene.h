#pragma once
/// \file viewer_scene.h
/// \brief The VTK side of pcl_ipd_viewer: a pcl::visualization::PCLVisualizer whose actors
/// follow a Replay incrementally (new triangles are appended to one vtkPolyData per frame,
/// removed ones become degenerate cells), plus overlays, legend and PNG output. Only this
/// file's .cpp includes VTK and PCL visualization headers.

#include "viewer_events.h"

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pcl_ipd_viewer {

enum class Colouring { Order, Component, Quality };
const char* colouringName(Colouring c);

/// What the input points show: those no triangle uses yet, all, or none.
enum class PointsMode { Unused, All, Off };

struct SceneOptions {
  int width = 1024;
  int height = 768;
  bool offscreen = false;
  Colouring colouring = Colouring::Order;
  PointsMode points = PointsMode::Unused;
  bool front = true;
  bool edges = false;                          ///< draw triangle edges
  std::array<double, 3> view{{0.0, 0.0, 1.0}}; ///< from the centre towards the camera
  std::string title = "pcl_ipd_viewer";
  std::string help;        ///< the help overlay's text (key h)
  std::string legend_note; ///< shown top right, e.g. the input file
  bool from_file = false;  ///< a mesh read from a file: "order" is the face order
};

class Scene {
public:
  /// Creates the render window: a display must be usable (see viewer_display.h).
  Scene(const std::vector<std::array<float, 3>>& positions, const Recording& recording,
        const SceneOptions& options);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  /// Brings the actors up to date with `replay`; `show_step` shows its last edge with the
  /// candidates (when it has one).
  void sync(Replay& replay, bool show_step);
  /// Forgets the uploaded triangles: call after Replay::reset().
  void restart();

  void setColouring(Colouring c);
  Colouring colouring() const;
  PointsMode cyclePoints();
  bool toggleFront();
  bool toggleEdges();
  bool toggleHelp();
  void resetView();
  void setStatus(const std::string& text);
  void setStepText(const std::string& text);

  void render();
  /// Renders and writes the window to a PNG file; empty string on success, else why not.
  std::string writePNG(const std::string& path);

  /// Interactive loop: `tick` runs every period_ms on the GUI thread and says whether to draw a
  /// new frame; `key(keysym, act)` is
  /// asked for every key press: it returns whether the viewer handles that key (then PCL's own
  /// binding is skipped) and acts on it only when `act` is true. Returns when the window closes.
  void run(int period_ms, std::function<bool()> tick,
           std::function<bool(const std::string& keysym, bool act)> key);
  /// Sends a key press through the interactor as if typed (scripted demos and tests).
  void injectKey(const std::string& keysym);
  /// Ends run() after the current tick.
  void quit();

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace pcl_ipd_viewer
