# LiDAR-inertial odometry (D4.4 §2).
file(GLOB SYLVA_ODOMETRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sylva_odometry ${SYLVA_ODOMETRY_SOURCES})
target_link_libraries(sylva_odometry PUBLIC sylva_core PRIVATE TBB::tbb)
