# The system (ARCHITECTURE.md "pipeline"): frame sources for every INPUT kind, the stages of D4.4
# Fig. 2 and Overcoming Nature Fig. 4, the threaded runner, the evaluation observers, the commands.
file(GLOB SYLVA_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sylva_pipeline ${SYLVA_PIPELINE_SOURCES})
target_link_libraries(sylva_pipeline PUBLIC sylva_core sylva_io sylva_odometry sylva_ros sylva_map sylva_grid sylva_fusion
  sylva_learning sylva_eval sylva_viz nlohmann_json::nlohmann_json PRIVATE TBB::tbb)
