add_library(sylva_io
  cloud_io.cpp
  image.cpp
  info.cpp
  kitti.cpp
  las.cpp
  pcd.cpp
  point_fields.cpp
  text.cpp
  ply.cpp
  sequence.cpp
  trajectory.cpp
)
target_link_libraries(sylva_io PUBLIC sylva_core nlohmann_json::nlohmann_json PRIVATE PNG::PNG)
