# grainpack::metrics — packing fraction, coordination, RDF, fabric, force chains, Voronoi, voxels.
# CGAL (tessellations) and OpenVDB (voxel fields) translation units are isolated static libraries.
grainpack_add_isolated(NAME grainpack_metrics_cgal SOURCES_DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/cgal LIBS CGAL::CGAL grainpack::geometry)
grainpack_add_isolated(NAME grainpack_metrics_vdb SOURCES_DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/vdb LIBS OpenVDB::openvdb grainpack::geometry)
if(TARGET grainpack_metrics_vdb)
  # The occupancy splatting loop runs one grid per OpenMP thread.
  target_link_libraries(grainpack_metrics_vdb PRIVATE OpenMP::OpenMP_CXX)
endif()
grainpack_add_module(NAME metrics DEPENDS grainpack::geometry)
get_target_property(_type grainpack_metrics TYPE)
if(NOT _type STREQUAL "INTERFACE_LIBRARY")
  target_link_libraries(grainpack_metrics PRIVATE nlohmann_json::nlohmann_json)
  foreach(_iso grainpack_metrics_cgal grainpack_metrics_vdb)
    if(${_iso}_FOUND)
      target_link_libraries(grainpack_metrics PRIVATE ${_iso})
    endif()
  endforeach()
endif()
