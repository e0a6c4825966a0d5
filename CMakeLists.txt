cmake_minimum_required(VERSION 3.22)
project(debias VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DEBIAS_WERROR "Treat warnings as errors" OFF)
option(DEBIAS_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(DEBIAS_BUILD_TESTS "Build the test suite" ON)
option(DEBIAS_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(GNUInstallDirs)
include(cmake/Dependencies.cmake)
set(DEBIAS_ALL_PARTS base geometry io cloud features odometry gp correction eval sim map pipeline cli)
if(DEBIAS_BUILD_BENCH)
  list(APPEND DEBIAS_ALL_PARTS bench)
endif()
debias_find_dependencies(${DEBIAS_ALL_PARTS})

add_library(debias_warnings INTERFACE)
target_compile_options(debias_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${DEBIAS_WERROR}>:-Werror>)
if(DEBIAS_SANITIZE)
  target_compile_options(debias_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(debias_warnings INTERFACE -fsanitize=address,undefined)
endif()

# One static library per module; sources are every .cpp in src/<module>/.
# Arrows point one way: a module may only depend on modules declared before it.
function(debias_module name)
  cmake_parse_arguments(M "" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(debias_${name} STATIC ${sources})
  add_library(debias::${name} ALIAS debias_${name})
  target_include_directories(debias_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(debias_${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS}
    $<BUILD_INTERFACE:debias_warnings>)
  set_target_properties(debias_${name} PROPERTIES EXPORT_NAME ${name})
  # One export per module, so the installed package loads (and finds the dependencies of) only
  # the components a project asks for.
  install(TARGETS debias_${name} EXPORT debias_${name}Targets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT debias_${name}Targets NAMESPACE debias:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/debias)
  set(modules "")
  foreach(dep ${M_PUBLIC_DEPS} ${M_PRIVATE_DEPS})
    if(dep MATCHES "^debias::(.+)$")
      list(APPEND modules ${CMAKE_MATCH_1})
    endif()
  endforeach()
  set(DEBIAS_MODULE_NAMES ${DEBIAS_MODULE_NAMES} ${name} PARENT_SCOPE)
  set(DEBIAS_MODULE_DEPS "${DEBIAS_MODULE_DEPS}set(_debias_deps_${name} ${modules})\n" PARENT_SCOPE)
endfunction()

configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/debias/version.hpp @ONLY)

debias_module(base       PUBLIC_DEPS TBB::tbb)
debias_module(geometry   PUBLIC_DEPS Eigen3::Eigen)
debias_module(io         PUBLIC_DEPS debias::base debias::geometry PRIVATE_DEPS ${DEBIAS_HDF5_TARGETS} ${DEBIAS_PCL_IO}
                                   ${DEBIAS_ROSBAG} spdlog::spdlog fmt::fmt)
# ROS 1's generated message headers use std::allocator<void>::rebind, which C++20 removed: the one
# translation unit that includes them is compiled as C++17 (its own header is C++17 too).
set_source_files_properties(src/io/rosbag.cpp TARGET_DIRECTORY debias_io PROPERTIES COMPILE_OPTIONS -std=c++17)
debias_module(cloud      PUBLIC_DEPS debias::io PRIVATE_DEPS TBB::tbb spdlog::spdlog)
debias_module(features   PUBLIC_DEPS debias::cloud)
debias_module(odometry   PUBLIC_DEPS debias::cloud PRIVATE_DEPS Ceres::ceres TBB::tbb spdlog::spdlog fmt::fmt)
debias_module(gp         PUBLIC_DEPS Eigen3::Eigen debias::io PRIVATE_DEPS Ceres::ceres TBB::tbb spdlog::spdlog)
# gp's dense kernels are built once per x86 ISA level and picked at run time (src/gp/dense_kernels.hpp).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/gp/dense_kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(src/gp/dense_kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx512f;-mavx512dq;-mavx512vl;-mavx512bw;-mavx2;-mfma")
endif()
debias_module(correction PUBLIC_DEPS debias::base debias::geometry)
debias_module(eval       PUBLIC_DEPS debias::base debias::geometry PRIVATE_DEPS nlohmann_json::nlohmann_json fmt::fmt)
debias_module(sim        PUBLIC_DEPS debias::io PRIVATE_DEPS ${DEBIAS_EMBREE} TBB::tbb spdlog::spdlog fmt::fmt)
debias_module(map        PUBLIC_DEPS debias::base debias::geometry PRIVATE_DEPS ${DEBIAS_OCTOMAP} TBB::tbb spdlog::spdlog fmt::fmt ZLIB::ZLIB)
debias_module(pipeline   PUBLIC_DEPS debias::features debias::odometry debias::gp debias::correction
                                     debias::eval debias::sim debias::map
                         PRIVATE_DEPS yaml-cpp TBB::tbb spdlog::spdlog nlohmann_json::nlohmann_json fmt::fmt Boost::headers)

add_library(debias_core INTERFACE)
add_library(debias::core ALIAS debias_core)
target_link_libraries(debias_core INTERFACE debias::pipeline)
set_target_properties(debias_core PROPERTIES EXPORT_NAME core)
install(TARGETS debias_core EXPORT debias_coreTargets)
install(EXPORT debias_coreTargets NAMESPACE debias:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/debias)
string(APPEND DEBIAS_MODULE_DEPS "set(_debias_deps_core pipeline)\n")

file(GLOB_RECURSE cli_sources CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(debias ${cli_sources})
target_link_libraries(debias PRIVATE debias::core CLI11::CLI11 spdlog::spdlog fmt::fmt
  nlohmann_json::nlohmann_json TBB::tbb debias_warnings)

if(DEBIAS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEBIAS_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Install: libraries, headers, the executable and a CMake package config.
install(TARGETS debias RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/debias DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/debias/version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/debias)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/debiasConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/debiasConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/debias)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/debiasConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/debiasConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/debiasConfigVersion.cmake
  cmake/Dependencies.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/debias)
