add_executable(sylva main.cpp odometry_command.cpp map_command.cpp fuse_command.cpp grid_command.cpp learning_commands.cpp scan_poses.cpp
  lidar_input.cpp voxel_votes.cpp run_command.cpp grid_truth.cpp view_command.cpp scan_gate.cpp)
target_link_libraries(sylva PRIVATE sylva_io sylva_sim sylva_eval sylva_odometry sylva_ros sylva_map sylva_fusion sylva_grid sylva_learning sylva_pipeline sylva_viz CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(sylva PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
