# pcl_ipd_bench: ImprovedIPD beside GP3 (and CGAL's advancing front when CGAL is found) on sampled
# shapes and the shipped data; not installed. scripts/bench.sh runs the published comparison.
# PCL's io pulls VTK, which needs the MPI look-up cmake/PclIpdDependencies.cmake made; features
# and surface are for the greedy-projection baseline.
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search features surface)

# Only bench_methods.cpp and gp3_baseline.cpp include the heavy PCL headers (load_pcd.cpp and
# machine_info.cpp light ones); the rest see Eigen and the test support only.
add_executable(pcl_ipd_bench
  pcl_ipd_bench.cpp
  bench_options.cpp
  bench_inputs.cpp
  load_pcd.cpp
  mesh_distance.cpp
  bench_methods.cpp
  gp3_baseline.cpp
  bench_child.cpp
  bench_quality.cpp
  bench_summary.cpp
  bench_csv.cpp
  bench_report.cpp
  machine_info.cpp
  organized_bench.cpp)
target_link_libraries(pcl_ipd_bench PRIVATE pcl_ipd_test_support pcl_features pcl_surface)
if(TARGET pcl_ipd_cli_support)
  target_link_libraries(pcl_ipd_bench PRIVATE pcl_ipd_cli_support)
else()
  # Apps switched off: build the shared loading code into the bench itself.
  target_sources(pcl_ipd_bench PRIVATE ${PROJECT_SOURCE_DIR}/apps/cli_support.cpp
    ${PROJECT_SOURCE_DIR}/apps/cloud_reader.cpp ${PROJECT_SOURCE_DIR}/apps/pcd_reader.cpp
    ${PROJECT_SOURCE_DIR}/apps/ply_reader.cpp)
  target_include_directories(pcl_ipd_bench PRIVATE ${PROJECT_SOURCE_DIR}/apps)
  target_link_libraries(pcl_ipd_bench PRIVATE pcl_io)
endif()
target_link_libraries(pcl_ipd_bench PRIVATE pcl_ipd::pcl_ipd pcl_search)
target_compile_options(pcl_ipd_bench PRIVATE ${PCL_IPD_WARNINGS})
# The shipped data files are the default inputs.
set_property(SOURCE bench_inputs.cpp organized_bench.cpp APPEND PROPERTY
  COMPILE_DEFINITIONS PCL_IPD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# CGAL (GPL) stays optional and benchmark-only: cgal_baseline.cmake finds it and, if found, adds
# the baseline and PCL_IPD_BENCH_HAVE_CGAL to pcl_ipd_bench.
include(${CMAKE_CURRENT_SOURCE_DIR}/cgal_baseline.cmake)
if(CGAL_FOUND AND CGAL_VERSION)
  set_property(SOURCE machine_info.cpp APPEND PROPERTY
    COMPILE_DEFINITIONS PCL_IPD_BENCH_CGAL_VERSION="${CGAL_VERSION}")
endif()

add_subdirectory(micro)
