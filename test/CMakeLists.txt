find_package(GTest REQUIRED)
include(GoogleTest)

# pcl_ipd_test_support (checker, samplers, mesh readers) is defined in support/, which the top
# level adds for the benchmark as well.

set(PCL_IPD_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(PCL_IPD_DEMO_DATA_DIR "${PROJECT_SOURCE_DIR}/data")

function(pcl_ipd_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pcl_ipd pcl_ipd_test_support GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${PCL_IPD_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    PCL_IPD_TEST_DATA_DIR="${PCL_IPD_TEST_DATA_DIR}"
    PCL_IPD_DEMO_DATA_DIR="${PCL_IPD_DEMO_DATA_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

pcl_ipd_add_test(test_support test_support.cpp)
pcl_ipd_add_test(test_geometry test_geometry.cpp)
pcl_ipd_add_test(test_neighbours test_neighbours.cpp)
pcl_ipd_add_test(test_api test_api.cpp test_header_only.cpp)
# Header-only use compiles FLANN's templates, which need its libraries (lz4) at link time.
target_link_libraries(test_api PRIVATE FLANN::FLANN)
pcl_ipd_add_test(test_bad_input test_bad_input.cpp)
pcl_ipd_add_test(test_shapes test_shapes.cpp)
pcl_ipd_add_test(test_resume test_resume.cpp)
pcl_ipd_add_test(test_blocks test_blocks.cpp)
if(OpenMP_CXX_FOUND)
  # To compare one thread with two.
  target_link_libraries(test_blocks PRIVATE OpenMP::OpenMP_CXX)
endif()
pcl_ipd_add_test(test_datasets test_datasets.cpp)
# The datasets test reads PLY/PCD through PCL's io module.
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search)
target_link_libraries(test_datasets PRIVATE pcl_io)
if(OpenMP_CXX_FOUND)
  # To run the library once on one thread and compare.
  target_link_libraries(test_datasets PRIVATE OpenMP::OpenMP_CXX)
endif()
# Organized clouds, compared with OrganizedFastMesh on the bundled RGB-D frames.
find_package(PCL 1.13 REQUIRED COMPONENTS surface)
pcl_ipd_add_test(test_organized test_organized.cpp)
target_link_libraries(test_organized PRIVATE pcl_io pcl_surface)
if(OpenMP_CXX_FOUND)
  target_link_libraries(test_organized PRIVATE OpenMP::OpenMP_CXX)
endif()
# Our PCD/PLY readers, compared with PCL's on valid files.
if(TARGET pcl_ipd_cli_support)
  pcl_ipd_add_test(test_cloud_reader test_cloud_reader.cpp)
  target_link_libraries(test_cloud_reader PRIVATE pcl_ipd_cli_support pcl_io)
  # Meshing in tiles (apps/tiled_reconstruct.h).
  pcl_ipd_add_test(test_tiled test_tiled.cpp)
  target_link_libraries(test_tiled PRIVATE pcl_ipd_cli_support)
  pcl_ipd_add_test(test_slabs test_slabs.cpp)
  target_link_libraries(test_slabs PRIVATE pcl_ipd_cli_support)
endif()

# Another project finds the installed package with CMAKE_PREFIX_PATH only.
add_test(NAME install_and_find_package
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/downstream/check_install.sh ${PROJECT_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/downstream_scratch)
set_tests_properties(install_and_find_package PROPERTIES TIMEOUT 600)

if(TARGET pcl_ipd_reconstruct)
  add_test(NAME cli_exit_codes_and_report
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_cli.sh $<TARGET_FILE:pcl_ipd_reconstruct>
            ${PCL_IPD_TEST_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_scratch
            $<TARGET_FILE:pcl_ipd_check_mesh>)
endif()

# pcl_ipd_bench on a 2k sphere: its CSV, ImprovedIPD's clean mesh, timeouts and exit codes.
if(TARGET pcl_ipd_bench)
  add_test(NAME bench_smoke
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench/check_bench.sh $<TARGET_FILE:pcl_ipd_bench>
            ${CMAKE_CURRENT_BINARY_DIR}/bench_scratch)
  set_tests_properties(bench_smoke PROPERTIES TIMEOUT 120)
endif()

# The growth viewer, headless (its own Xvfb) and under xvfb-run.
if(TARGET pcl_ipd_viewer)
  add_subdirectory(viewer)
endif()

# The adversarial campaign against pcl_ipd_reconstruct (generator and runner in fuzz/).
if(TARGET pcl_ipd_reconstruct)
  add_subdirectory(fuzz)
endif()

# MSVC defines no M_PI unless asked: the public headers must not use it.
add_test(NAME public_headers_need_no_M_PI
  COMMAND sh -c "! grep -rn 'M_PI' '${PROJECT_SOURCE_DIR}/include'")
