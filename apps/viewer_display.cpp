#include "viewer_display.h"

#include <X11/Xlib.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace pcl_ipd_viewer {

std::string probeDisplay() {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) {
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    if (wayland && *wayland)
      return "WAYLAND_DISPLAY is set but DISPLAY is not: this VTK build draws through X11 "
             "only, so it needs XWayland (DISPLAY)";
    return "no display: DISPLAY is not set";
  }
  Display* dpy = XOpenDisplay(display);
  if (!dpy) return std::string("cannot connect to the X display '") + display + "'";
  int opcode = 0, event = 0, error = 0;
  const bool glx = XQueryExtension(dpy, "GLX", &opcode, &event, &error);
  XCloseDisplay(dpy);
  if (!glx) return std::string("the X display '") + display + "' has no GLX (OpenGL) extension";
  return {};
}

namespace {

std::string readAll(std::FILE* f) {
  std::string s;
  if (!f) return s;
  std::fflush(f);
  std::rewind(f);
  char buf[512];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  // Only the last lines matter, and Xvfb's font warnings are noise.
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  if (s.size() > 600) s = "..." + s.substr(s.size() - 600);
  return s;
}

} // namespace

std::string PrivateXServer::start(int width, int height, double timeout_seconds) {
  stop();
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0)
    return std::string("cannot create a pipe for Xvfb: ") + std::strerror(errno);
  log_ = std::tmpfile();

  // Everything the child needs is prepared before fork(): only async-signal-safe calls follow.
  const std::string fd_text = std::to_string(fds[1]);
  const std::string screen =
      std::to_string(std::max(width, 1280)) + "x" + std::to_string(std::max(height, 1024)) + "x24";
  std::vector<std::string> args = {"Xvfb",     "-displayfd", fd_text,     "-screen",
                                   "0",        screen,       "-nolisten", "tcp",
                                   "-noreset", "+extension", "GLX"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int log_fd = log_ ? fileno(log_) : -1;
  const pid_t parent = getpid();

  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return std::string("cannot start Xvfb: ") + std::strerror(errno);
  }
  if (pid == 0) {
    // Die with the viewer even if it is killed; stay out of its terminal's process group so
    // that Ctrl-C reaches the viewer only, which then stops the server in order.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);
    setpgid(0, 0);
    fcntl(fds[1], F_SETFD, 0); // the write end must survive exec
    const int null_fd = open("/dev/null", O_RDWR);
    if (null_fd >= 0) {
      dup2(null_fd, 0);
      dup2(null_fd, 1);
    }
    if (log_fd >= 0) dup2(log_fd, 2);
    execvp("Xvfb", argv.data());
    const char msg[] = "cannot run Xvfb: not found in PATH (Debian package: xvfb)\n";
    if (write(2, msg, sizeof msg - 1) < 0) _exit(127);
    _exit(127);
  }
  close(fds[1]);
  pid_ = pid;

  // Xvfb writes the display number and a newline once it accepts connections.
  std::string number;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds);
  bool done = false, failed = false;
  while (!done && !failed) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    if (left <= 0) break;
    pollfd p{fds[0], POLLIN, 0};
    const int r = poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) break;
    if (r == 0) continue;
    char buf[32];
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      failed = true; // EOF: Xvfb exited
      break;
    }
    for (ssize_t k = 0; k < n; ++k) {
      if (buf[k] == '\n') done = true;
      if (!done && buf[k] >= '0' && buf[k] <= '9') number += buf[k];
    }
  }
  close(fds[0]);
  if (!done || number.empty()) {
    stop();
    std::string why = readAll(log_);
    if (log_) {
      std::fclose(log_);
      log_ = nullptr;
    }
    if (!failed && why.empty()) why = "no display number within the time limit";
    return "cannot start Xvfb" + (why.empty() ? std::string() : ": " + why);
  }
  display_ = ":" + number;
  setenv("DISPLAY", display_.c_str(), 1);
  return {};
}

void PrivateXServer::stop() {
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    int status = 0;
    // Xvfb exits within milliseconds of SIGTERM; do not hang on one that does not.
    for (int i = 0; i < 200; ++i) {
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_ || (r < 0 && errno != EINTR)) {
        pid_ = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
      pid_ = -1;
    }
  }
  display_.clear();
}

PrivateXServer::~PrivateXServer() {
  stop();
  if (log_) std::fclose(log_);
}

} // namespace pcl_ipd_viewer
