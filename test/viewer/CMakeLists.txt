# Tests of pcl_ipd_viewer (apps/): headless images (a private Xvfb, and xvfb-run), frames,
# meshes read from files, bad input, missing displays, and the event recorder against the mesh.
# Included from test/CMakeLists.txt by add_subdirectory(viewer); paths are relative to this
# directory, so it also works from a wrapper project.
if(NOT TARGET pcl_ipd_viewer OR NOT TARGET pcl_ipd_reconstruct)
  message(STATUS "pcl_ipd_viewer tests skipped: the apps are not built")
  return()
endif()

get_filename_component(PCL_IPD_VIEWER_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../data" ABSOLUTE)

# The recorder replays exactly the mesh the library returns (and costs little: it prints the
# overhead; run it by hand on data/bun_zipper.ply with 3 runs for the README numbers).
add_executable(viewer_record_check record_check.cpp)
target_link_libraries(viewer_record_check PRIVATE
  pcl_ipd_viewer_events pcl_ipd_cli_support pcl_search)
target_compile_options(viewer_record_check PRIVATE ${PCL_IPD_WARNINGS})
add_test(NAME viewer_recorder_replays_mesh
  COMMAND viewer_record_check ${PCL_IPD_VIEWER_TEST_DATA}/bun0.pcd 2)
set_tests_properties(viewer_recorder_replays_mesh PROPERTIES TIMEOUT 60)
add_test(NAME viewer_recorder_replays_mesh_milk
  COMMAND viewer_record_check ${PCL_IPD_VIEWER_TEST_DATA}/milk.pcd 1)
set_tests_properties(viewer_recorder_replays_mesh_milk PROPERTIES TIMEOUT 60)

# The image checks read PNGs with Python's standard library only (zlib, struct).
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(WARNING "python3 not found: pcl_ipd_viewer's image tests are not registered")
  return()
endif()

foreach(case help screenshot frames until mesh_file xvfb_run missing_file empty_cloud
             no_display bad_arguments)
  add_test(NAME viewer_${case}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_tests.sh ${case}
            $<TARGET_FILE:pcl_ipd_viewer> $<TARGET_FILE:pcl_ipd_reconstruct>
            ${Python3_EXECUTABLE} ${PCL_IPD_VIEWER_TEST_DATA}
            ${CMAKE_CURRENT_BINARY_DIR}/work_${case})
  set_tests_properties(viewer_${case} PROPERTIES TIMEOUT 60)
endforeach()

if(PCL_IPD_SANITIZE)
  # Mesa dlcloses its driver at exit, and the driver's globals point to blocks it never frees:
  # once it is unmapped LeakSanitizer sees them unreferenced, and names them after whatever
  # library lies next in memory (ours), so no suppression could target them. Loading the driver
  # up front keeps it mapped to the end; nothing is then reported, and no check is relaxed.
  find_file(PCL_IPD_GL_DRIVER swrast_dri.so PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/dri
            /usr/lib/dri NO_DEFAULT_PATH)
  if(PCL_IPD_GL_DRIVER)
    foreach(case screenshot frames until mesh_file xvfb_run)
      set_property(TEST viewer_${case} APPEND PROPERTY ENVIRONMENT "LD_PRELOAD=${PCL_IPD_GL_DRIVER}")
    endforeach()
  endif()
endif()
