# Finds PCL (and through it Eigen, FLANN, Boost, VTK) from the Debian packages.

# Debian 12's VTK config refers to a VTK::mpi target that only exists once MPI has been looked
# for; without this, find_package(PCL) fails for the components that pull in VTK.
find_package(MPI COMPONENTS C QUIET)

set(PCL_IPD_PCL_COMPONENTS common kdtree search)
find_package(PCL 1.13 REQUIRED COMPONENTS ${PCL_IPD_PCL_COMPONENTS})
set(PCL_IPD_PCL_LIBRARIES pcl_common pcl_kdtree pcl_search)

find_package(OpenMP QUIET COMPONENTS CXX)

if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(PCL_IPD_WARNINGS -Wall -Wextra -Wpedantic)
endif()
