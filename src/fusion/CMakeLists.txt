# Camera segmentation and image-LiDAR fusion (Overcoming Nature §IV-A, §V-B). OpenCV stays private.
file(GLOB SYLVA_FUSION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sylva_fusion ${SYLVA_FUSION_SOURCES})
target_link_libraries(sylva_fusion PUBLIC sylva_core sylva_io PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_dnn)
target_include_directories(sylva_fusion SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
