# A stand-alone project that uses an installed grainpack through find_package.
cmake_minimum_required(VERSION 3.18)
project(grainpack_consumer LANGUAGES CXX)
find_package(grainpack 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE grainpack::geometry)
