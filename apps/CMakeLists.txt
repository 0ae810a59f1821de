# Command-line programs: pcl_ipd_reconstruct, and the loading/writing code it shares with the
# bench.
include(GNUInstallDirs)

# The readers and writers are our own (cloud_reader.h, cli_support.h say why), so the
# programs need no pcl_io; only the viewer's VTK display does.
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search)

add_library(pcl_ipd_cli_support STATIC
  cli_support.cpp cli_options.cpp cloud_reader.cpp pcd_reader.cpp ply_reader.cpp
  tiled_reconstruct.cpp tile_support.cpp slab_tasks.cpp)
# The Python module links it too.
set_target_properties(pcl_ipd_cli_support PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(pcl_ipd_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(pcl_ipd_cli_support SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_link_libraries(pcl_ipd_cli_support PUBLIC pcl_ipd::pcl_ipd pcl_common)
target_compile_options(pcl_ipd_cli_support PRIVATE ${PCL_IPD_WARNINGS})

add_executable(pcl_ipd_reconstruct pcl_ipd_reconstruct.cpp)
target_link_libraries(pcl_ipd_reconstruct PRIVATE pcl_ipd::pcl_ipd pcl_ipd_cli_support pcl_search)
target_compile_options(pcl_ipd_reconstruct PRIVATE ${PCL_IPD_WARNINGS})

install(TARGETS pcl_ipd_reconstruct RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# --- pcl_ipd_viewer: replays the growth in PCL's VTK viewer ---------------------------------------
# The event recording and replay (viewer_events) and the X display handling (viewer_display)
# need no VTK; only viewer_scene.cpp and viewer_vtk.cpp include the visualization headers. The
# test programs in test/viewer link pcl_ipd_viewer_events too.
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search visualization)
find_package(X11 REQUIRED)

add_library(pcl_ipd_viewer_events STATIC viewer_events.cpp)
target_include_directories(pcl_ipd_viewer_events PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pcl_ipd_viewer_events PUBLIC pcl_ipd::pcl_ipd)
target_compile_options(pcl_ipd_viewer_events PRIVATE ${PCL_IPD_WARNINGS})

add_executable(pcl_ipd_viewer
  pcl_ipd_viewer.cpp viewer_options.cpp viewer_scene.cpp viewer_vtk.cpp viewer_display.cpp)
target_link_libraries(pcl_ipd_viewer PRIVATE
  pcl_ipd_viewer_events pcl_ipd_cli_support pcl_search pcl_io pcl_visualization X11::X11)
target_compile_options(pcl_ipd_viewer PRIVATE ${PCL_IPD_WARNINGS})

install(TARGETS pcl_ipd_viewer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
