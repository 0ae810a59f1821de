# pcl_ipd_bench: timings on sampled spheres and given files (not installed).
# PCL's io pulls VTK, which needs the MPI look-up cmake/PclIpdDependencies.cmake made; features
# and surface are for the greedy-projection baseline (--gp3).
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search features surface)

add_executable(pcl_ipd_bench pcl_ipd_bench.cpp gp3_baseline.cpp)
target_link_libraries(pcl_ipd_bench PRIVATE pcl_features pcl_surface)
if(TARGET pcl_ipd_cli_support)
  target_link_libraries(pcl_ipd_bench PRIVATE pcl_ipd_cli_support)
else()
  # Apps switched off: build the shared loading code into the bench itself.
  target_sources(pcl_ipd_bench PRIVATE ${PROJECT_SOURCE_DIR}/apps/cli_support.cpp)
  target_include_directories(pcl_ipd_bench PRIVATE ${PROJECT_SOURCE_DIR}/apps)
  target_link_libraries(pcl_ipd_bench PRIVATE pcl_io)
endif()
target_link_libraries(pcl_ipd_bench PRIVATE pcl_ipd::pcl_ipd pcl_search)
target_compile_options(pcl_ipd_bench PRIVATE ${PCL_IPD_WARNINGS})
add_subdirectory(micro)
