#pragma once
/// \file bench_options.h
/// \brief Command line of pcl_ipd_bench.

#include "bench_methods.h"

#include "support/shapes.h"

#include <cstddef>
#include <string>
#include <vector>

namespace pcl_ipd_bench {

struct Options {
  std::vector<std::string> shapes{"sphere", "torus", "genus2", "cube", "thinSlab"};
  std::vector<std::size_t> sizes{10000, 100000, 1000000};
  std::vector<double> noise{0.0, 0.1}; ///< Gaussian sigma along the normal, in mean spacings
  /// Blue noise is the easy case; independent random points have the clusters and gaps of scans.
  std::vector<pcl_ipd_test::Sampling> sampling{pcl_ipd_test::Sampling::BlueNoise,
                                               pcl_ipd_test::Sampling::Random};
  std::vector<Method> methods;    ///< default: every method this build has
  std::vector<std::string> files; ///< default: the shipped data, see shippedFiles()
  int repeat = 3;
  int block_points = -1;     ///< for ipd and ipd-kdtree; -1: the library's default
  double timeout = 600;      ///< seconds per method run, and as long again for its quality checks
  std::string markdown, csv; ///< output files; markdown goes to stdout when not given
  std::string plot;    ///< image the markdown links to (made afterwards from the CSV by gnuplot)
  std::string note;    ///< a line printed under the report's title
  std::string command; ///< the command line as given, for the report
};

/// Parses argv; prints usage and exits on -h (status 0) or on a usage error (status 2).
Options parseOptions(int argc, char** argv);

} // namespace pcl_ipd_bench
