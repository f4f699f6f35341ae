add_library(sylva_io
  cloud_io.cpp
  info.cpp
  kitti.cpp
  las.cpp
  pcd.cpp
  text.cpp
  ply.cpp
  trajectory.cpp
)
target_link_libraries(sylva_io PUBLIC sylva_core nlohmann_json::nlohmann_json)
