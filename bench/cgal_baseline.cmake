# Optional CGAL baseline for pcl_ipd_bench: include() after add_executable(pcl_ipd_bench ...).
# CGAL is GPL, so it is only ever a benchmark dependency, never linked into pcl_ipd.
# Debian 12: apt-get install libcgal-dev (header-only CGAL 5.5; it pulls in libgmp-dev,
# libmpfr-dev and the Boost headers CGAL's config looks for).

# CGAL's config appends its own Find modules (FindEigen3, FindTBB, ...) to CMAKE_MODULE_PATH;
# restore it so later find_package calls in this directory see the project's modules only.
set(_pcl_ipd_cgal_module_path "${CMAKE_MODULE_PATH}")
find_package(CGAL QUIET)
set(CMAKE_MODULE_PATH "${_pcl_ipd_cgal_module_path}")
unset(_pcl_ipd_cgal_module_path)

if(CGAL_FOUND AND TARGET CGAL::CGAL)
  if(NOT TARGET Eigen3::Eigen)
    find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  endif()
  # An object library of its own, because CGAL::CGAL's usage requirements (-frounding-math among
  # them) would otherwise apply to every source of pcl_ipd_bench and change the code generated
  # for the timings of pcl_ipd itself. Linking it privately keeps them on this one TU.
  add_library(pcl_ipd_bench_cgal OBJECT ${CMAKE_CURRENT_LIST_DIR}/cgal_baseline.cpp)
  target_link_libraries(pcl_ipd_bench_cgal PRIVATE CGAL::CGAL Eigen3::Eigen)
  # CGAL's headers come in as an imported target's, hence -isystem: the project's warnings
  # report our code only.
  target_compile_options(pcl_ipd_bench_cgal PRIVATE ${PCL_IPD_WARNINGS})
  target_link_libraries(pcl_ipd_bench PRIVATE pcl_ipd_bench_cgal)
  target_compile_definitions(pcl_ipd_bench PRIVATE PCL_IPD_BENCH_HAVE_CGAL)
  message(STATUS "pcl_ipd_bench: CGAL ${CGAL_VERSION} baseline on (advancing front)")
  if(CMAKE_BUILD_TYPE AND NOT CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo|MinSizeRel)$")
    message(STATUS "pcl_ipd_bench: CGAL is slow unoptimised; its timings mean little in a "
                   "${CMAKE_BUILD_TYPE} build")
  endif()
else()
  message(STATUS "pcl_ipd_bench: CGAL baseline off (CGAL not found; apt-get install libcgal-dev)")
endif()
