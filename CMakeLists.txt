cmake_minimum_required(VERSION 3.16)

# The version lives in package.xml only, so ROS tooling and CMake never disagree.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/package.xml" PCL_IPD_PACKAGE_XML)
string(REGEX MATCH "<version>([0-9]+\\.[0-9]+\\.[0-9]+)</version>" _ "${PCL_IPD_PACKAGE_XML}")
project(pcl_ipd VERSION ${CMAKE_MATCH_1} LANGUAGES C CXX) # C: FindMPI, see cmake/PclIpdDependencies.cmake

option(PCL_IPD_BUILD_TESTS "Build the unit tests" ON)
option(PCL_IPD_BUILD_APPS "Build the command-line programs" ON)
option(PCL_IPD_BUILD_BENCH "Build the benchmark program" ON)

option(PCL_IPD_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PCL_IPD_FUZZ "Build only the libFuzzer targets (needs clang; implies the sanitizers)" OFF)

if(PCL_IPD_SANITIZE OR PCL_IPD_FUZZ)
  # Any undefined behaviour ends the run, so that a test or a fuzz input that triggers it fails.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Eigen stops trusting malloc's alignment under ASan (its own aligned allocator then stores an
  # offset before each block), but PCL's libraries were built without ASan and allocate the
  # plain way: a block PCL allocated and our code frees (a GP3 object's members, say) would be
  # freed at the wrong address. Same allocator as the libraries we link, as without ASan.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(PCL_IPD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PCL_IPD_FUZZ needs clang (CXX=clang++): libFuzzer is part of it")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  set(PCL_IPD_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  set(PCL_IPD_BUILD_APPS OFF CACHE BOOL "" FORCE)
  set(PCL_IPD_BUILD_BENCH OFF CACHE BOOL "" FORCE)
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(PclIpdDependencies)

# --- the library -------------------------------------------------------------------------
add_library(pcl_ipd SHARED
  src/engine/nearest_neighbours.cpp
  src/engine/neighbourhood.cpp
  src/engine/sheets.cpp
  src/engine/mesh_state.cpp
  src/engine/influence_region.cpp
  src/engine/energy.cpp
  src/engine/triangle_grid.cpp
  src/engine/integrity.cpp
  src/engine/grower.cpp
  src/engine/front_loops.cpp
  src/engine/adoption.cpp
  src/engine/seeding.cpp
  src/engine/surface_checks.cpp
  src/engine/hole_filler.cpp
  src/engine/blocks.cpp
  src/engine/spatial_order.cpp
  src/engine/triangulate.cpp
  src/engine/resume_crop.cpp
  src/engine/reconstruct.cpp
  src/engine/grid_chart.cpp
  src/engine/grid_mesh.cpp
  src/engine/grid_holes.cpp
  src/engine/organized.cpp
  src/improved_ipd.cpp
)
add_library(pcl_ipd::pcl_ipd ALIAS pcl_ipd)
target_include_directories(pcl_ipd
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>
  PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(pcl_ipd SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_link_libraries(pcl_ipd PUBLIC ${PCL_IPD_PCL_LIBRARIES})
target_compile_options(pcl_ipd PRIVATE ${PCL_IPD_WARNINGS})
if(OpenMP_CXX_FOUND)
  # kNN queries and per-point preparation run in parallel; results do not depend on the thread
  # count.
  target_link_libraries(pcl_ipd PRIVATE OpenMP::OpenMP_CXX)
endif()
set_target_properties(pcl_ipd PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

# Before any add_subdirectory: bench/ and apps/ register smoke tests too.
if(PCL_IPD_BUILD_TESTS)
  enable_testing()
endif()
if(PCL_IPD_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(PCL_IPD_BUILD_TESTS OR PCL_IPD_BUILD_BENCH OR PCL_IPD_FUZZ)
  # The tests' mesh checker and shape samplers; the bench reports quality with the same code.
  add_subdirectory(test/support)
endif()
if(PCL_IPD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(PCL_IPD_BUILD_TESTS)
  add_subdirectory(test)
endif()

if(PCL_IPD_FUZZ)
  add_subdirectory(test/fuzz/libfuzzer)
endif()

# The Python package (python/): on by default where Debian's pybind11 is installed; not in
# sanitizer builds, whose runtime the interpreter would have to preload. It links the programs'
# file readers (apps/).
if(NOT PCL_IPD_SANITIZE AND NOT PCL_IPD_FUZZ AND PCL_IPD_BUILD_APPS)
  add_subdirectory(python)
endif()

include(PclIpdInstall)
