#pragma once
/// \file viewer_display.h
/// \brief Finding an X display that VTK can render on, before VTK is asked to: Debian's VTK 9.1
/// renders through X11/GLX only and calls abort() when it cannot connect (also for off-screen
/// rendering), so pcl_ipd_viewer checks first and, for --offscreen without a usable display,
/// starts a private Xvfb server of its own.

#include <sys/types.h>

#include <cstdio>
#include <string>

namespace pcl_ipd_viewer {

/// Checks $DISPLAY: set, reachable, and offering GLX. Returns an empty string when VTK can use
/// it, else a sentence saying what is wrong (mentions WAYLAND_DISPLAY when only that is set).
std::string probeDisplay();

/// A private Xvfb on a free display number (chosen by Xvfb itself through -displayfd, so
/// parallel instances never race for one). Sets DISPLAY for this process while it runs; the
/// server is terminated by the destructor, and by the kernel should this process die first.
class PrivateXServer {
public:
  PrivateXServer() = default;
  PrivateXServer(const PrivateXServer&) = delete;
  PrivateXServer& operator=(const PrivateXServer&) = delete;
  ~PrivateXServer();

  /// Starts `Xvfb` from PATH with a screen of at least width x height; returns an empty string
  /// on success, else why it failed (Xvfb missing, or its own error output).
  std::string start(int width, int height, double timeout_seconds = 20.0);
  void stop();
  bool running() const { return pid_ > 0; }
  const std::string& display() const { return display_; }

private:
  pid_t pid_ = -1;
  std::string display_;
  std::FILE* log_ = nullptr; ///< Xvfb's stderr, read back when it fails
};

} // namespace pcl_ipd_viewer
