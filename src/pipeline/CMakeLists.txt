# The full system of D4.4 Fig. 2 (issue 7): the bounded queue that links the stages of `sylva run`
# and the top-down traversability image.
file(GLOB SYLVA_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sylva_pipeline ${SYLVA_PIPELINE_SOURCES})
target_link_libraries(sylva_pipeline PUBLIC sylva_core sylva_io sylva_map sylva_viz)
