# Dependency discovery for the Debian 12 builds of the design card's libraries.
# The order matters (see docs/building.md):
#  * Eigen3 in CONFIG mode before CGAL, because CGALConfig appends its own FindEigen3 to
#    CMAKE_MODULE_PATH, which defines no Eigen3::Eigen target and breaks fcl's link interface.
#  * TBB in CONFIG mode before OpenVDB's module path, otherwise OpenVDB's FindTBB is used.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB CONFIG REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(ccd REQUIRED)            # config reports 2.0 for the 2.1 package: ask for no version
find_package(fcl 0.7 REQUIRED)
find_package(CGAL REQUIRED)

# OpenVDB ships only a Find module, in a multiarch directory.
find_file(GRAINPACK_FIND_OPENVDB FindOpenVDB.cmake
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB /usr/lib/cmake/OpenVDB /usr/local/lib/cmake/OpenVDB
  NO_DEFAULT_PATH)
if(NOT GRAINPACK_FIND_OPENVDB)
  message(FATAL_ERROR "FindOpenVDB.cmake not found: install libopenvdb-dev (scripts/install-deps.sh)")
endif()
get_filename_component(_grainpack_openvdb_dir ${GRAINPACK_FIND_OPENVDB} DIRECTORY)
list(APPEND CMAKE_MODULE_PATH ${_grainpack_openvdb_dir})
find_package(OpenVDB REQUIRED)

if(GRAINPACK_BUILD_APPS)
  find_package(CLI11 REQUIRED)
endif()
if(GRAINPACK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # voro++ is used only as an independent cross-check in tests: no CMake or pkg-config files.
  find_path(VORO_INCLUDE_DIR voro++/voro++.hh REQUIRED)
  find_library(VORO_LIBRARY voro++ REQUIRED)
endif()
if(GRAINPACK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
