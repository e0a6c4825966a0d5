find_package(benchmark REQUIRED)
# One Google Benchmark program per file in bench/: bench/<name>.cpp -> bench_<name>.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE debias::core benchmark::benchmark TBB::tbb debias_warnings)
  target_compile_definitions(bench_${name} PRIVATE DEBIAS_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data")
endforeach()
target_link_libraries(bench_odometry_kitti PRIVATE debias_pcl_registration)
# GCC 12 reports a false -Warray-bounds inside xmmintrin.h for Eigen's Umeyama as PCL's GICP
# instantiates it (an unaligned 4-float load of a 3-float vector; Eigen's known pattern).
target_compile_options(bench_odometry_kitti PRIVATE -Wno-array-bounds)
