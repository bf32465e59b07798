# grainpack::geometry — the shared layer: shapes, poses, meshes, the packing file, size
# distributions and assemblies, narrow-phase contact and the broad phase.
grainpack_add_isolated(NAME grainpack_geometry_cgal SOURCES_DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/cgal LIBS CGAL::CGAL)
grainpack_add_module(NAME geometry)
target_link_libraries(grainpack_geometry PUBLIC nlohmann_json::nlohmann_json PRIVATE ccd fcl)
if(grainpack_geometry_cgal_FOUND)
  target_link_libraries(grainpack_geometry PRIVATE grainpack_geometry_cgal)
endif()
