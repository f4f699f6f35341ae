# Figures, report.html and the viewer's data (issue 11): colour maps, drawing, annotated PNGs.
file(GLOB SYLVA_VIZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sylva_viz ${SYLVA_VIZ_SOURCES})
target_link_libraries(sylva_viz PUBLIC sylva_core sylva_io sylva_map sylva_eval nlohmann_json::nlohmann_json)
