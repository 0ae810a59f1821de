// Command-line parsing shared by pcl_ipd_reconstruct and pcl_ipd_viewer: strict number parsing
// and the reconstruction options (-k, -theta, ...), so both programs accept exactly the same.
#pragma once

#include <pcl_ipd/engine/types.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <new>
#include <string>

namespace pcl_ipd_cli {

/// Anything wrong on the command line; the programs turn it into exit status 2.
struct UsageError {
  std::string message;
};

long long parseInteger(const std::string& option, const std::string& text);
int parseInt(const std::string& option, const std::string& text);
double parseDouble(const std::string& option, const std::string& text);
/// "x,y,z"; unless `nonzero` is false, not the zero vector.
Eigen::Vector3d parseVector(const std::string& option, const std::string& text,
                            bool nonzero = true);
/// "x,y,z" as parseVector() reads it, to 9 significant digits (for reports).
std::string formatVector(const Eigen::Vector3d& v);
/// "2G", "512M", "100k" or a plain byte count (K, M, G, T are powers of 1024).
/// Throws UsageError naming `option`.
std::uint64_t parseByteSize(const std::string& option, const std::string& text);
/// Degrees in the given range (open or closed at each end), returned in radians.
double parseDegrees(const std::string& option, const std::string& text, double lo, bool lo_open,
                    double hi, bool hi_open);

/// Applies `arg` to `params` if it is a reconstruction option, taking its value from `value`;
/// returns false for any other argument. `given` is the argument as typed, for messages.
bool parseReconstructionOption(const std::string& arg, const std::string& given,
                               const std::function<std::string()>& value,
                               pcl_ipd::Parameters& params);

/// The help lines of the reconstruction options, with the defaults of `Parameters`.
std::string reconstructionOptionsHelp();

/// The main() both programs share: -h anywhere prints the usage (exit 0), no argument or a
/// UsageError exits 2, any other exception (out of memory on a huge cloud) exits 1.
template <class Options>
int runProgram(int argc, char** argv, void (*usage)(std::FILE*, const char*),
               Options (*parse)(int, char**), int (*run)(const Options&)) {
  const char* slash = std::strrchr(argv[0], '/');
  const char* program = slash ? slash + 1 : argv[0];
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "-h") == 0 || std::strcmp(argv[i], "--help") == 0) {
      usage(stdout, program);
      return 0;
    }
  if (argc < 2) {
    usage(stderr, program);
    return 2;
  }
  try {
    const Options options = parse(argc, argv);
    return run(options);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s\n", e.message.c_str());
    return 2;
  } catch (const std::bad_alloc&) {
    // The readers bound memory by the file's size; this is a cloud too large for the machine.
    std::fprintf(stderr, "Error: not enough memory for this cloud\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
    return 1;
  }
}

} // namespace pcl_ipd_cli
