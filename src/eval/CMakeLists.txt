# Every metric against ground truth (D4.4 §5, Overcoming Nature §VI): trajectory (evo-compatible),
# per-point classification, voxel traversability, grid; timing statistics. Plain types in, numbers
# out: the pipeline's observers hand frames to these.
file(GLOB SYLVA_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sylva_eval ${SYLVA_EVAL_SOURCES})
target_link_libraries(sylva_eval PUBLIC sylva_core sylva_io sylva_grid nlohmann_json::nlohmann_json)
