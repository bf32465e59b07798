# grainpack_add_module(NAME <name> [DEPENDS <targets>...])
# One library per module: public headers in <module>/include, sources globbed from <module>/src
# (not its subfolders: the slow CGAL/OpenVDB translation units live in src/cgal and src/vdb and are
# built as separate static libraries so that their flags and compile cost stay isolated).
function(grainpack_add_module)
  cmake_parse_arguments(M "" "NAME" "DEPENDS" ${ARGN})
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  if(NOT _sources)
    # A module still being written: headers only, so the rest of the tree configures.
    add_library(grainpack_${M_NAME} INTERFACE)
    add_library(grainpack::${M_NAME} ALIAS grainpack_${M_NAME})
    set_target_properties(grainpack_${M_NAME} PROPERTIES EXPORT_NAME ${M_NAME})
    target_include_directories(grainpack_${M_NAME} INTERFACE
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(grainpack_${M_NAME} INTERFACE Eigen3::Eigen ${M_DEPENDS})
    install(TARGETS grainpack_${M_NAME} EXPORT grainpackTargets)
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    return()
  endif()
  add_library(grainpack_${M_NAME} ${_sources})
  add_library(grainpack::${M_NAME} ALIAS grainpack_${M_NAME})
  set_target_properties(grainpack_${M_NAME} PROPERTIES EXPORT_NAME ${M_NAME} OUTPUT_NAME grainpack_${M_NAME})
  target_include_directories(grainpack_${M_NAME} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(grainpack_${M_NAME} PUBLIC cxx_std_20)
  target_compile_options(grainpack_${M_NAME} PRIVATE -Wall -Wextra -Wpedantic)
  target_link_libraries(grainpack_${M_NAME} PUBLIC Eigen3::Eigen ${M_DEPENDS} PRIVATE OpenMP::OpenMP_CXX)
  install(TARGETS grainpack_${M_NAME} EXPORT grainpackTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# grainpack_add_isolated(NAME <name> SOURCES_DIR <dir> LIBS <targets>...)
# A small static library for the translation units that include CGAL or OpenVDB, linked PRIVATE
# into its module; returns nothing if the folder has no sources yet.
function(grainpack_add_isolated)
  cmake_parse_arguments(I "" "NAME;SOURCES_DIR" "LIBS" ${ARGN})
  file(GLOB _sources CONFIGURE_DEPENDS ${I_SOURCES_DIR}/*.cpp)
  if(NOT _sources)
    return()
  endif()
  add_library(${I_NAME} STATIC ${_sources})
  target_include_directories(${I_NAME} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${I_NAME} PRIVATE Eigen3::Eigen ${I_LIBS})
  target_compile_options(${I_NAME} PRIVATE -Wall -Wextra)
  set(${I_NAME}_FOUND TRUE PARENT_SCOPE)
endfunction()
