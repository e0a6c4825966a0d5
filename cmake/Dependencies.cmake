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
