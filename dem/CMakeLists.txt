# grainpack::dem — gravitational deposition with Hertz-Mindlin contacts.
grainpack_add_module(NAME dem DEPENDS grainpack::geometry)
get_target_property(_type grainpack_dem TYPE)
if(NOT _type STREQUAL "INTERFACE_LIBRARY")
  target_link_libraries(grainpack_dem PRIVATE nlohmann_json::nlohmann_json)
endif()
