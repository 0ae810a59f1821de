#pragma once
// Adversarial inputs for pcl_ipd_reconstruct: hostile files (broken headers, lying counts,
// truncations, mutations, things that are not files) and hostile clouds in valid files (NaN,
// copies, collinear and coplanar sets, far outliers, georeferenced offsets, tiny scales), each
// with the options to run it with. Written for this project; deterministic for a given seed.

#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ipd_fuzz {

/// What a case may legitimately end in.
enum class Expect : std::uint8_t {
  Mesh,     ///< exit 0 and a clean mesh
  Error,    ///< exit 1 or 2 with a clear message
  Either,   ///< a clean mesh or a clear error
  Interrupt ///< exit 128 + signal, soon after the signal (the runner sends it)
};

struct Case {
  std::string name;              ///< unique, used for file names and the report
  std::string input;             ///< path of the input (created by makeCases)
  std::vector<std::string> args; ///< extra options
  Expect expect = Expect::Either;
  int signal = 0;             ///< for Interrupt: signal sent after signal_delay seconds
  double signal_delay = 0;    ///< seconds
  bool second_signal = false; ///< send it twice: the program must then end at once
};

/// Writes every case's input below `dir` (created) and returns the cases. `data` is the test
/// data directory: its OFF meshes' vertices are real shapes to move and damage.
std::vector<Case> makeCases(const std::string& dir, const std::string& data, std::uint64_t seed);

} // namespace pcl_ipd_fuzz
