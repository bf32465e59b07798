# grainpack::packing — the extended Monte Carlo packer (He et al. 1999, with rotations).
grainpack_add_module(NAME packing DEPENDS grainpack::geometry)
get_target_property(_type grainpack_packing TYPE)
if(NOT _type STREQUAL "INTERFACE_LIBRARY")
  target_link_libraries(grainpack_packing PRIVATE nlohmann_json::nlohmann_json)
endif()
