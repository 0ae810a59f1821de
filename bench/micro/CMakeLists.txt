# pcl_ipd_microbench: Google Benchmark timings of the engine's hot parts (not installed).
# Optional: without Google Benchmark the rest of the build is unaffected.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: pcl_ipd_microbench is not built")
  return()
endif()

add_executable(pcl_ipd_microbench
  fixtures.cpp
  bench_neighbours.cpp
  bench_region.cpp
  bench_integrity.cpp
  bench_pipeline.cpp)
# The engine's internal headers (src/engine) are not installed; the shared library exports
# their symbols, so linking it is enough.
target_include_directories(pcl_ipd_microbench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(pcl_ipd_microbench PRIVATE pcl_ipd::pcl_ipd pcl_search
                      benchmark::benchmark benchmark::benchmark_main)
target_compile_options(pcl_ipd_microbench PRIVATE ${PCL_IPD_WARNINGS})

if(PCL_IPD_BUILD_TESTS)
  # A smoke test: the fast benchmarks run a few iterations each, so a broken fixture or an
  # engine change that makes them fail shows up in ctest. No timing is checked.
  add_test(NAME microbench_smoke
    COMMAND pcl_ipd_microbench --benchmark_min_time=0.01
            "--benchmark_filter=BM_(Region|CandidateEnergy|GridQuery|IntegrityFits|TrianglesConflict)")
  # Google Benchmark exits 0 on a filter that matches nothing and on skipped benchmarks.
  set_tests_properties(microbench_smoke PROPERTIES
    TIMEOUT 120
    FAIL_REGULAR_EXPRESSION "Failed to match any benchmarks;ERROR OCCURRED")
endif()
