# Google Benchmark programs, one per file: bench/<name>.cpp -> bench_<name>.
file(GLOB _bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_src ${_bench_sources})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(bench_${_name} ${_src})
  target_link_libraries(bench_${_name} PRIVATE grainpack::geometry grainpack::packing grainpack::dem grainpack::metrics
    benchmark::benchmark ccd fcl OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
endforeach()
