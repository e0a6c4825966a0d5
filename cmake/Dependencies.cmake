# Finds every dependency of debias. Also included by the installed package config,
# so a project that calls find_package(debias) gets the same targets.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)  # map: PNG pictures
find_package(Boost REQUIRED)  # pipeline: Student-t quantiles (header-only Boost.Math)
find_package(octomap REQUIRED)
find_package(embree 3 REQUIRED)

find_package(HDF5 REQUIRED COMPONENTS C CXX)
if(NOT TARGET debias_hdf5)
  add_library(debias_hdf5 INTERFACE IMPORTED)
  target_include_directories(debias_hdf5 INTERFACE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(debias_hdf5 INTERFACE ${HDF5_LIBRARIES} ${HDF5_CXX_LIBRARIES})
  target_compile_definitions(debias_hdf5 INTERFACE ${HDF5_DEFINITIONS})
endif()
set(DEBIAS_HDF5_TARGETS debias_hdf5)

# Known trap on Debian: PCL's VTK config needs MPI::MPI_C to exist first.
find_package(MPI COMPONENTS C QUIET)
find_package(PCL 1.10 REQUIRED COMPONENTS common io filters kdtree search registration)
if(NOT TARGET debias_pcl_io)
  add_library(debias_pcl_io INTERFACE IMPORTED)
  target_include_directories(debias_pcl_io INTERFACE ${PCL_INCLUDE_DIRS})
  target_link_libraries(debias_pcl_io INTERFACE ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES})
endif()
set(DEBIAS_PCL_IO debias_pcl_io)
# PCL's registration (Generalized-ICP): only the odometry benchmark's peer uses it.
if(NOT TARGET debias_pcl_registration)
  add_library(debias_pcl_registration INTERFACE IMPORTED)
  target_include_directories(debias_pcl_registration INTERFACE ${PCL_INCLUDE_DIRS})
  target_link_libraries(debias_pcl_registration INTERFACE ${PCL_COMMON_LIBRARIES} ${PCL_FILTERS_LIBRARIES}
                                                          ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES}
                                                          ${PCL_REGISTRATION_LIBRARIES})
endif()

if(NOT TARGET debias_octomap)
  add_library(debias_octomap INTERFACE IMPORTED)
  target_include_directories(debias_octomap INTERFACE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(debias_octomap INTERFACE ${OCTOMAP_LIBRARIES})
endif()
set(DEBIAS_OCTOMAP debias_octomap)
set(DEBIAS_EMBREE embree)

# ROS 1 bags (Debian's librosbag-dev, libsensor-msgs-dev, libnav-msgs-dev): the storage library
# alone, without roscpp. Found by path: Debian's rosbag_storage.pc requires a pluginlib.pc that
# Debian does not ship, and its CMake configs expect a catkin workspace.
if(NOT TARGET debias_rosbag)
  find_path(DEBIAS_ROSBAG_INCLUDE_DIR rosbag/view.h REQUIRED)
  find_path(DEBIAS_ROS_MSGS_INCLUDE_DIR sensor_msgs/PointCloud2.h nav_msgs/Odometry.h REQUIRED)
  # rosbag/bag.h includes pluginlib, which includes class_loader, rcpputils, rcutils and
  # ament_index_cpp: Debian puts each of them one folder deeper (/usr/include/<name>/<name>/).
  set(debias_rosbag_includes ${DEBIAS_ROSBAG_INCLUDE_DIR} ${DEBIAS_ROS_MSGS_INCLUDE_DIR})
  foreach(dep pluginlib/class_loader.hpp class_loader/multi_library_class_loader.hpp rcpputils/shared_library.hpp
              rcutils/types.h ament_index_cpp/get_package_prefix.hpp)
    get_filename_component(name ${dep} DIRECTORY)
    find_path(DEBIAS_ROS_${name}_INCLUDE_DIR ${dep} PATH_SUFFIXES ${name} REQUIRED)
    list(APPEND debias_rosbag_includes ${DEBIAS_ROS_${name}_INCLUDE_DIR})
  endforeach()
  set(debias_rosbag_libraries)
  foreach(lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge)
    find_library(DEBIAS_ROS_${lib}_LIBRARY ${lib} REQUIRED)
    list(APPEND debias_rosbag_libraries ${DEBIAS_ROS_${lib}_LIBRARY})
  endforeach()
  add_library(debias_rosbag INTERFACE IMPORTED)
  target_include_directories(debias_rosbag INTERFACE ${debias_rosbag_includes})
  target_link_libraries(debias_rosbag INTERFACE ${debias_rosbag_libraries} Boost::headers)
endif()
set(DEBIAS_ROSBAG debias_rosbag)
