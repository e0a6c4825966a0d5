# A downstream project: find_package(debias) from an installed prefix and use the metric.
cmake_minimum_required(VERSION 3.22)
project(debias_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(debias REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE debias::eval)
