# Closed-loop navigation in the simulated forest (issue 23): platform model, cost grids from
# sylva's maps, planner, follower, the truth's judge, and `sylva navigate` (the runner fed live).
file(GLOB SYLVA_NAVIGATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sylva_navigation ${SYLVA_NAVIGATION_SOURCES})
target_link_libraries(sylva_navigation PUBLIC sylva_core sylva_sim sylva_grid sylva_map sylva_pipeline sylva_viz
  nlohmann_json::nlohmann_json)
