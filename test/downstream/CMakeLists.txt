# A project that uses an installed pcl_ipd through find_package only.
cmake_minimum_required(VERSION 3.16)
project(pcl_ipd_downstream C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(pcl_ipd REQUIRED)
add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE pcl_ipd::pcl_ipd)
