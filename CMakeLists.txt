cmake_minimum_required(VERSION 3.18)   # FindOpenVDB requires >= 3.18
project(grainpack VERSION 0.1.0 DESCRIPTION "Random packings of spheres, ellipsoids and poly-ellipsoids" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BUILD_SHARED_LIBS "Build the grainpack module libraries as shared libraries" ON)
option(GRAINPACK_BUILD_APPS "Build the grainpack command-line tool" ON)
option(GRAINPACK_BUILD_TESTS "Build the GoogleTest suites" ON)
option(GRAINPACK_BUILD_BENCH "Build the Google Benchmark programs" ON)

include(GNUInstallDirs)
include(cmake/GrainpackDependencies.cmake)
include(cmake/GrainpackModule.cmake)

# Installed binaries find the installed libraries next to them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

add_subdirectory(geometry)
add_subdirectory(packing)
add_subdirectory(dem)
add_subdirectory(metrics)
if(GRAINPACK_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(GRAINPACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRAINPACK_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# --- find_package(grainpack) support -------------------------------------------------------
include(CMakePackageConfigHelpers)
install(EXPORT grainpackTargets NAMESPACE grainpack:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grainpack)
configure_package_config_file(cmake/grainpackConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/grainpackConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grainpack)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/grainpackConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/grainpackConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/grainpackConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grainpack)
