# Semantic-geometric grid (Overcoming Nature §IV-B..F).
file(GLOB SYLVA_GRID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sylva_grid ${SYLVA_GRID_SOURCES})
target_link_libraries(sylva_grid PUBLIC sylva_core)
