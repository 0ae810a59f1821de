// Command-line parsing shared by pcl_ipd_reconstruct and pcl_ipd_viewer: strict number parsing
// and the reconstruction options (-k, -theta, ...), so both programs accept exactly the same.
#pragma once

#include <pcl_ipd/engine/types.h>

#include <functional>
#include <string>

namespace pcl_ipd_cli {

/// Anything wrong on the command line; the programs turn it into exit status 2.
struct UsageError {
  std::string message;
};

long long parseInteger(const std::string& option, const std::string& text);
int parseInt(const std::string& option, const std::string& text);
double parseDouble(const std::string& option, const std::string& text);
/// "x,y,z", not the zero vector.
Eigen::Vector3d parseVector(const std::string& option, const std::string& text);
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

} // namespace pcl_ipd_cli
