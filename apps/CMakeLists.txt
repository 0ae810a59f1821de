# Command-line programs: pcl_ipd_reconstruct, and the loading/writing code it shares with the
# bench.
include(GNUInstallDirs)

# pcl_io is needed here only; it pulls VTK, which needs the MPI look-up that
# cmake/PclIpdDependencies.cmake already made.
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search)

add_library(pcl_ipd_cli_support STATIC cli_support.cpp)
target_include_directories(pcl_ipd_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(pcl_ipd_cli_support SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_link_libraries(pcl_ipd_cli_support PUBLIC pcl_common PRIVATE pcl_io)
target_compile_options(pcl_ipd_cli_support PRIVATE ${PCL_IPD_WARNINGS})

add_executable(pcl_ipd_reconstruct pcl_ipd_reconstruct.cpp)
target_link_libraries(pcl_ipd_reconstruct PRIVATE pcl_ipd::pcl_ipd pcl_ipd_cli_support pcl_search)
target_compile_options(pcl_ipd_reconstruct PRIVATE ${PCL_IPD_WARNINGS})

install(TARGETS pcl_ipd_reconstruct RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
