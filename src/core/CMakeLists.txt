# data/classes/*.yaml compiled in (core/class_map.hpp): every class map file is read by the library.
file(GLOB SYLVA_CLASS_MAPS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/classes/*.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SYLVA_CLASS_MAPS})
set(SYLVA_CLASS_MAP_ENTRIES "")
foreach(f ${SYLVA_CLASS_MAPS})
  get_filename_component(stem ${f} NAME_WE)
  file(READ ${f} text)
  string(APPEND SYLVA_CLASS_MAP_ENTRIES "      {\"${stem}\", R\"sylva_yaml(${text})sylva_yaml\"},\n")
endforeach()
configure_file(class_maps.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/class_maps.cpp @ONLY)

add_library(sylva_core
  allocator.cpp
  class_map.cpp
  key_table.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/class_maps.cpp
  classes.cpp
  config.cpp
  lie.cpp
  point_cloud.cpp
  file_util.cpp
)
target_include_directories(sylva_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(sylva_core PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)
target_compile_definitions(sylva_core PUBLIC SYLVA_VERSION="${PROJECT_VERSION}")
