add_library(sylva_sim
  camera.cpp
  imu.cpp
  lidar.cpp
  obstacles.cpp
  scene.cpp
  sequence.cpp
  trajectory.cpp
  world.cpp
)
target_link_libraries(sylva_sim PUBLIC sylva_core sylva_io PRIVATE embree TBB::tbb PNG::PNG)
