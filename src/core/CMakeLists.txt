add_library(sylva_core
  allocator.cpp
  classes.cpp
  config.cpp
  lie.cpp
  point_cloud.cpp
  file_util.cpp
)
target_include_directories(sylva_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(sylva_core PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)
target_compile_definitions(sylva_core PUBLIC SYLVA_VERSION="${PROJECT_VERSION}")
