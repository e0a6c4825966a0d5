# A downstream project, C++ only: find_package(debias) from an installed prefix and use the metric.
# debias::eval needs Eigen, TBB, fmt and nlohmann_json; asking for it alone must not make this
# project find PCL, VTK, HDF5 or Ceres. With -DCONSUMER_ALL=ON the whole package (core) is found,
# HDF5 included, still without the C language.
cmake_minimum_required(VERSION 3.22)
project(debias_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
option(CONSUMER_ALL "find every component" OFF)
if(CONSUMER_ALL)
  find_package(debias REQUIRED)
else()
  find_package(debias REQUIRED COMPONENTS eval)
  foreach(pkg PCL HDF5 Ceres VTK octomap embree)
    if(${pkg}_FOUND)
      message(FATAL_ERROR "debias::eval alone made this project find ${pkg}")
    endif()
  endforeach()
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE debias::eval)
