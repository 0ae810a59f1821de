#include "bench_child.h"

#include "bench_inputs.h"

#include <malloc.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <string>

namespace pcl_ipd_bench {
namespace {

using Clock = std::chrono::steady_clock;

/// A "VmRSS:" / "VmHWM:" line of /proc/self/status, in bytes; -1 when absent.
long long statusBytes(const char* key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  const std::size_t len = std::strlen(key);
  while (std::getline(status, line))
    if (line.compare(0, len, key) == 0) return std::atoll(line.c_str() + len) * 1024;
  return -1;
}

/// "5" resets VmHWM to the current resident set (Linux >= 4.0), so that the peak seen later is
/// this run's and not the parent's sampling or an earlier run's.
bool resetPeak() {
  std::FILE* f = std::fopen("/proc/self/clear_refs", "w");
  if (!f) return false;
  const bool ok = std::fputs("5", f) >= 0;
  return std::fclose(f) == 0 && ok;
}

void copyText(char* dst, std::size_t size, const std::string& text) {
  std::snprintf(dst, size, "%s", text.c_str());
}

bool writeAll(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t w = ::write(fd, p, size);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    size -= static_cast<std::size_t>(w);
  }
  return true;
}

enum class ReadResult { Complete, Closed, Timeout };

ReadResult readAll(int fd, void* data, std::size_t size, Clock::time_point deadline) {
  char* p = static_cast<char*>(data);
  while (size > 0) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) return ReadResult::Timeout;
    pollfd pfd{fd, POLLIN, 0};
    const int ready = ::poll(&pfd, 1, static_cast<int>(std::min<long long>(left, 1 << 30)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) return ReadResult::Closed;
    if (ready == 0) continue; // the loop head sees the deadline
    const ssize_t r = ::read(fd, p, size);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return ReadResult::Closed;
    p += r;
    size -= static_cast<std::size_t>(r);
  }
  return ReadResult::Complete;
}

// Exit code of a child whose quality check threw after it had sent its Measurement.
constexpr int kCheckThrew = 4;

[[noreturn]] void childMain(int fd, Method method, const Input& input, bool full_check) {
  Measurement m;
  bool sent = false;
  try {
    std::unique_ptr<Runner> runner =
        makeRunner(method, input.points, input.scan ? &input.sensor : nullptr);
    // Give back what the parent freed (sampling scratch) so the baseline is what is in use.
    malloc_trim(0);
    m.peak_reset = resetPeak();
    m.baseline_bytes = statusBytes("VmRSS:");
    const auto start = Clock::now();
    runner->run();
    m.total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    m.peak_bytes = std::max(0LL, statusBytes("VmHWM:") - m.baseline_bytes);
    for (const StageTime& s : runner->stages()) {
      if (m.stage_count == Measurement::kMaxStages) break;
      copyText(m.stages[m.stage_count].name, sizeof(m.stages[0].name), s.name);
      m.stages[m.stage_count++].seconds = s.seconds;
    }
    m.ok = true;
    if (!writeAll(fd, &m, sizeof(m))) ::_exit(3);
    sent = true;
    const auto triangles = runner->triangles();
    runner.reset();
    const Quality q = measureQuality(input, triangles, full_check);
    ::_exit(writeAll(fd, &q, sizeof(q)) ? 0 : 3);
  } catch (const std::exception& e) {
    copyText(m.error, sizeof(m.error), e.what());
  } catch (...) {
    copyText(m.error, sizeof(m.error), "unknown exception");
  }
  if (sent) { // the parent now waits for a Quality, which this is not
    std::fprintf(stderr, "pcl_ipd_bench: quality check of %s on %s: %s\n", methodKey(method),
                 input.name.c_str(), m.error);
    ::_exit(kCheckThrew);
  }
  ::_exit(writeAll(fd, &m, sizeof(m)) ? 0 : 3);
}

struct ExitStatus {
  int signal = 0; ///< the signal that killed the child, 0 if none
  int code = 0;   ///< its exit code otherwise
  std::string describe() const {
    if (signal) {
      const char* name = sigabbrev_np(signal);
      return name ? std::string("SIG") + name : "signal " + std::to_string(signal);
    }
    return code ? "exit code " + std::to_string(code) : "";
  }
};

ExitStatus reap(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  ExitStatus e;
  if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
  if (WIFEXITED(status)) e.code = WEXITSTATUS(status);
  return e;
}

std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g s", s);
  return text;
}

} // namespace

RunRecord runIsolated(Method method, const Input& input, double timeout_seconds, bool full_check) {
  RunRecord rec;
  int fds[2];
  if (::pipe(fds) != 0) {
    rec.detail = std::string("pipe: ") + std::strerror(errno);
    return rec;
  }
  // Buffered output would otherwise be written twice, once by each process.
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    rec.detail = std::string("fork: ") + std::strerror(errno);
    ::close(fds[0]);
    ::close(fds[1]);
    return rec;
  }
  if (pid == 0) {
    ::close(fds[0]);
    childMain(fds[1], method, input, full_check);
  }
  ::close(fds[1]);
  const auto limit =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_seconds));

  const ReadResult got =
      readAll(fds[0], &rec.measurement, sizeof(rec.measurement), Clock::now() + limit);
  if (got == ReadResult::Timeout) {
    ::kill(pid, SIGKILL);
    reap(pid);
    ::close(fds[0]);
    rec.outcome = Outcome::Timeout;
    rec.detail = "> " + seconds(timeout_seconds);
    return rec;
  }
  if (got == ReadResult::Closed) {
    const ExitStatus e = reap(pid);
    ::close(fds[0]);
    rec.outcome = e.signal ? Outcome::Crashed : Outcome::Failed;
    rec.detail = e.describe();
    if (rec.detail.empty()) rec.detail = "no result from the child";
    return rec;
  }
  if (!rec.measurement.ok) {
    reap(pid);
    ::close(fds[0]);
    rec.outcome = Outcome::Failed;
    rec.detail = rec.measurement.error;
    return rec;
  }

  rec.outcome = Outcome::Ok;
  const ReadResult checked =
      readAll(fds[0], &rec.quality, sizeof(rec.quality), Clock::now() + limit);
  if (checked == ReadResult::Timeout) {
    ::kill(pid, SIGKILL);
    reap(pid);
    rec.quality_problem = "quality check timed out (> " + seconds(timeout_seconds) + ")";
  } else if (checked == ReadResult::Closed) {
    const ExitStatus e = reap(pid);
    rec.quality_problem = e.code == kCheckThrew ? "quality check threw (message on stderr)"
                                                : "quality check failed (" + e.describe() + ")";
  } else {
    rec.has_quality = true;
    reap(pid);
  }
  ::close(fds[0]);
  return rec;
}

} // namespace pcl_ipd_bench
