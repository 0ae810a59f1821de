# import pcl_ipd: the pybind11 module _pcl_ipd and the pure-Python package around it, staged in
# ${CMAKE_CURRENT_BINARY_DIR} (what the tests put on PYTHONPATH) and installed under the prefix
# in lib/pythonX.Y/site-packages, where colcon's environment hooks look.
include(GNUInstallDirs)
# Debian's interpreter, where it is: numpy, pytest and open3d are its packages, and another
# python3 first on PATH (pyenv, a venv) would not see them.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(pybind11_FOUND AND Python3_FOUND)
  option(PCL_IPD_BUILD_PYTHON "Build the Python package (pybind11)" ON)
else()
  option(PCL_IPD_BUILD_PYTHON "Build the Python package (pybind11)" OFF)
  if(PCL_IPD_BUILD_PYTHON)
    message(FATAL_ERROR "PCL_IPD_BUILD_PYTHON needs pybind11-dev and python3-dev")
  endif()
  message(STATUS "pcl_ipd: pybind11 not found, the Python package is not built")
  return()
endif()
if(NOT PCL_IPD_BUILD_PYTHON)
  return()
endif()

# NO_EXTRAS: no link-time optimisation, which only lengthens the build of one small file.
pybind11_add_module(_pcl_ipd MODULE NO_EXTRAS src/module.cpp src/slabs.cpp)
# pcl_ipd_cli_support: the slab tasks and the file readers they share with the programs.
target_link_libraries(_pcl_ipd PRIVATE pcl_ipd pcl_ipd_cli_support)
target_compile_options(_pcl_ipd PRIVATE ${PCL_IPD_WARNINGS})
set(PCL_IPD_PY_STAGE "${CMAKE_CURRENT_BINARY_DIR}/stage")
set_target_properties(_pcl_ipd PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY "${PCL_IPD_PY_STAGE}/pcl_ipd"
  # Finds libpcl_ipd beside it in the build tree, and in the prefix's lib once installed.
  BUILD_RPATH "$<TARGET_FILE_DIR:pcl_ipd>"
  INSTALL_RPATH "$ORIGIN/../../..")
file(GLOB PCL_IPD_PY_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/pcl_ipd/*.py")
foreach(f ${PCL_IPD_PY_SOURCES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} "${PCL_IPD_PY_STAGE}/pcl_ipd/${name}" COPYONLY)
endforeach()

set(PCL_IPD_PY_DIR
  "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages")
install(TARGETS _pcl_ipd LIBRARY DESTINATION "${PCL_IPD_PY_DIR}/pcl_ipd")
install(FILES ${PCL_IPD_PY_SOURCES} DESTINATION "${PCL_IPD_PY_DIR}/pcl_ipd")
configure_file(pcl_ipd_dask.in "${CMAKE_CURRENT_BINARY_DIR}/pcl_ipd_dask" @ONLY)
install(PROGRAMS "${CMAKE_CURRENT_BINARY_DIR}/pcl_ipd_dask" DESTINATION "${CMAKE_INSTALL_BINDIR}")

if(PCL_IPD_BUILD_TESTS)
  add_test(NAME python_package
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_package PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PCL_IPD_PY_STAGE};PCL_IPD_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
endif()
