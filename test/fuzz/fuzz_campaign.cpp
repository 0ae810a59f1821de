// Runs pcl_ipd_reconstruct on every adversarial case of fuzz_cases.cpp and asserts, per case:
// no crash (death by a signal), no hang (a time limit), and either a clean mesh by the test
// checker or a clear error (exit 1 or 2, a message without C++ internals). Prints the counts and
// exits non-zero if any case broke a rule.
//
// Usage: fuzz_campaign <pcl_ipd_reconstruct> <scratch dir> <test data dir> [seed]
//        [seconds per case] [memory limit per case, MiB; 0: none]
// The memory limit (RLIMIT_DATA) makes "memory is bounded by what the file holds" a hard
// check: a reader that believed a lying header would die of it here. Sanitized builds reserve
// terabytes of shadow memory and are run without it.

#include "fuzz_cases.h"

#include <support/mesh_checker.h>
#include <support/mesh_io.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

using Clock = std::chrono::steady_clock;

struct Outcome {
  bool exited = false;
  int code = -1;  ///< exit status when exited
  int signal = 0; ///< the signal that ended it, when not exited
  bool timed_out = false;
  double seconds = 0;
  double after_signal = 0; ///< seconds from the (last) signal we sent to the end
};

std::string readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// Whether process pid has a handler installed for signal sig (Linux: SigCgt in /proc).
bool catches(pid_t pid, int sig) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("SigCgt:", 0) == 0) {
      const unsigned long long mask = std::stoull(line.substr(7), nullptr, 16);
      return (mask >> (sig - 1)) & 1ULL;
    }
  return false;
}

Outcome runCase(const std::string& program, const pcl_ipd_fuzz::Case& c, const std::string& out,
                const std::string& log, double limit, std::uint64_t memory_mib) {
  std::vector<std::string> argv = {program, c.input, out, "-q"};
  argv.insert(argv.end(), c.args.begin(), c.args.end());
  const auto start = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    if (memory_mib > 0) {
      const rlimit cap{memory_mib << 20, memory_mib << 20};
      setrlimit(RLIMIT_DATA, &cap);
    }
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    dup2(fd, STDERR_FILENO);
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, STDOUT_FILENO);
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    execv(program.c_str(), args.data());
    _exit(127);
  }
  Outcome o;
  int status = 0;
  bool signalled = false, second = false;
  Clock::time_point signal_time{};
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    const double t = std::chrono::duration<double>(Clock::now() - start).count();
    // Not before the program catches the signal: under the sanitizers its start-up can outlast
    // the delay, and a signal that early ends it the default way, which is no finding.
    if (c.signal && !signalled && t >= c.signal_delay && catches(pid, c.signal)) {
      kill(pid, c.signal);
      signalled = true;
      signal_time = Clock::now();
    } else if (c.second_signal && signalled && !second && t >= c.signal_delay + 0.02) {
      kill(pid, c.signal);
      second = true;
      signal_time = Clock::now();
    }
    if (t > limit) {
      o.timed_out = true;
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  o.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (signalled) o.after_signal = std::chrono::duration<double>(Clock::now() - signal_time).count();
  if (!o.timed_out) {
    o.exited = WIFEXITED(status);
    o.code = o.exited ? WEXITSTATUS(status) : -1;
    o.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  }
  return o;
}

// What a user must never see: the program's internals instead of what is wrong with the input.
bool unclear(const std::string& err) {
  if (err.find_first_not_of(" \n\t") == std::string::npos) return true;
  for (const char* leak : {"std::", "_M_", "bad_alloc", "terminate called", "what():", "Assertion",
                           "vector::", "basic_string", "Segmentation"})
    if (err.find(leak) != std::string::npos) return true;
  return false;
}

} // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(
        stderr, "usage: %s <pcl_ipd_reconstruct> <scratch dir> <data dir> [seed] [seconds] [MiB]\n",
        argv[0]);
    return 2;
  }
  const std::string program = argv[1];
  const std::string dir = argv[2];
  const std::uint64_t seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
  const double limit = argc > 5 ? std::strtod(argv[5], nullptr) : 60.0;
  const std::uint64_t memory_mib = argc > 6 ? std::strtoull(argv[6], nullptr, 10) : 0;
  std::filesystem::remove_all(dir);
  const std::vector<pcl_ipd_fuzz::Case> cases = pcl_ipd_fuzz::makeCases(dir + "/in", argv[3], seed);
  std::filesystem::create_directories(dir + "/out");

  int crashes = 0, hangs = 0, invalid = 0, unclear_errors = 0, unexpected = 0, meshes = 0,
      errors = 0;
  double slowest = 0;
  std::string slowest_name;
  for (const auto& c : cases) {
    const std::string out = dir + "/out/" + c.name + ".ply";
    const std::string log = dir + "/out/" + c.name + ".log";
    std::filesystem::remove(out);
    const Outcome o = runCase(program, c, out, log, limit, memory_mib);
    const std::string err = readFile(log);
    std::string verdict;
    if (o.timed_out) {
      ++hangs;
      verdict = "HANG";
    } else if (!o.exited && c.second_signal && o.signal == c.signal) {
      // The second signal ends the program the default way: that is the point.
    } else if (!o.exited) {
      ++crashes;
      verdict = "CRASH (signal " + std::to_string(o.signal) + ")";
    } else if (c.expect == pcl_ipd_fuzz::Expect::Interrupt) {
      if (o.code != 128 + c.signal || o.after_signal > 5.0) {
        ++unexpected;
        verdict = "exit " + std::to_string(o.code) + " " + std::to_string(o.after_signal) +
                  " s after the signal, wanted " + std::to_string(128 + c.signal);
      }
    } else if (o.code == 0) {
      ++meshes;
      pcl_ipd_test::Points pts;
      pcl_ipd_test::Triangles tris;
      if (!pcl_ipd_test::readPLY(out, pts, tris)) {
        ++invalid;
        verdict = "exit 0 but no readable mesh";
      } else {
        const pcl_ipd_test::MeshReport m = pcl_ipd_test::checkMesh(pts, tris);
        if (!m.isCleanManifold() || m.out_of_range_indices) {
          ++invalid;
          verdict = "INVALID MESH " + m.summary();
        } else if (c.expect == pcl_ipd_fuzz::Expect::Error) {
          ++unexpected;
          verdict = "a mesh where an error was expected";
        } else if (c.expect == pcl_ipd_fuzz::Expect::Mesh && tris.empty()) {
          ++unexpected;
          verdict = "an empty mesh";
        }
      }
    } else if (o.code == 1 || o.code == 2) {
      ++errors;
      if (unclear(err)) {
        ++unclear_errors;
        verdict = "UNCLEAR ERROR";
      } else if (c.expect == pcl_ipd_fuzz::Expect::Mesh) {
        ++unexpected;
        verdict = "an error where a mesh was expected";
      }
    } else {
      ++unexpected;
      verdict = "exit " + std::to_string(o.code);
    }
    if (o.seconds > slowest) slowest = o.seconds, slowest_name = c.name;
    std::printf("%-8s %-40s %6.2f s  exit %3d  %s\n", verdict.empty() ? "ok" : "FAIL",
                c.name.c_str(), o.seconds, o.code, verdict.c_str());
    if (!verdict.empty()) {
      std::istringstream lines(err);
      std::string line;
      for (int l = 0; l < 4 && std::getline(lines, line); ++l)
        std::printf("         | %s\n", line.c_str());
    }
  }
  std::printf("\ncases %zu | meshes %d | errors %d | crashes %d | hangs %d | invalid meshes %d | "
              "unclear errors %d | unexpected outcomes %d | slowest %.2f s (%s)\n",
              cases.size(), meshes, errors, crashes, hangs, invalid, unclear_errors, unexpected,
              slowest, slowest_name.c_str());
  return crashes + hangs + invalid + unclear_errors + unexpected == 0 ? 0 : 1;
}
