file(GLOB _grainpack_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/grainpack/*.cpp)
add_executable(grainpack ${_grainpack_cli_sources})
target_compile_options(grainpack PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(grainpack PRIVATE grainpack::geometry grainpack::packing grainpack::dem grainpack::metrics
  CLI11::CLI11 nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
install(TARGETS grainpack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
