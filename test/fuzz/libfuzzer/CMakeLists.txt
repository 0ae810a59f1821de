# libFuzzer targets (configure with CXX=clang++ -DPCL_IPD_FUZZ=ON; scripts/fuzz.sh does that and
# runs each for a fixed time from its seed corpus in corpus/<target>).
find_package(PCL 1.13 REQUIRED COMPONENTS common)

# The readers are compiled in directly, without the rest of the programs' support code (the
# writers, the option parsing), which the fuzzer does not exercise.
add_executable(fuzz_readers fuzz_readers.cpp
  ${PROJECT_SOURCE_DIR}/apps/cloud_reader.cpp ${PROJECT_SOURCE_DIR}/apps/pcd_reader.cpp
  ${PROJECT_SOURCE_DIR}/apps/ply_reader.cpp)
target_include_directories(fuzz_readers PRIVATE ${PROJECT_SOURCE_DIR}/apps)
target_include_directories(fuzz_readers SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(fuzz_readers PRIVATE pcl_common)
target_link_options(fuzz_readers PRIVATE -fsanitize=fuzzer)
target_compile_options(fuzz_readers PRIVATE ${PCL_IPD_WARNINGS})

add_executable(fuzz_triangulate fuzz_triangulate.cpp)
target_link_libraries(fuzz_triangulate PRIVATE pcl_ipd pcl_ipd_test_support)
target_link_options(fuzz_triangulate PRIVATE -fsanitize=fuzzer)
target_compile_options(fuzz_triangulate PRIVATE ${PCL_IPD_WARNINGS})
