# Probabilistic occupancy + traversability map on OpenVDB (D4.4 §4).
file(GLOB SYLVA_MAP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sylva_map ${SYLVA_MAP_SOURCES})
target_link_libraries(sylva_map PUBLIC sylva_core PRIVATE OpenVDB::openvdb TBB::tbb)
