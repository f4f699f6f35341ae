# Trajectory metrics (ATE, RPE) that agree with evo; later segmentation, map and grid metrics.
file(GLOB SYLVA_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sylva_eval ${SYLVA_EVAL_SOURCES})
target_link_libraries(sylva_eval PUBLIC sylva_core sylva_io)
