# The mesh checker and shape samplers, shared by the tests and the benchmark (which reports the
# same quality numbers the tests assert on). They are independent of the library on purpose: the
# checks must not share its bugs.
add_library(pcl_ipd_test_support STATIC
  mesh_checker.cpp
  shapes.cpp
  mesh_io.cpp
  scans.cpp)
# Included as "support/shapes.h", as in the tests.
target_include_directories(pcl_ipd_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_include_directories(pcl_ipd_test_support SYSTEM PUBLIC ${EIGEN_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})
target_compile_options(pcl_ipd_test_support PRIVATE ${PCL_IPD_WARNINGS})

add_executable(pcl_ipd_check_mesh check_mesh_file.cpp)
target_link_libraries(pcl_ipd_check_mesh PRIVATE pcl_ipd_test_support)
target_compile_options(pcl_ipd_check_mesh PRIVATE ${PCL_IPD_WARNINGS})
