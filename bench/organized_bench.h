#pragma once
/// \file organized_bench.h
/// \brief `pcl_ipd_bench --organized`: ImprovedIPD on the grid beside OrganizedFastMesh.

namespace pcl_ipd_bench {

/// Prints the comparison as markdown on stdout; returns the exit status.
int runOrganizedBench(int argc, char** argv);

} // namespace pcl_ipd_bench
