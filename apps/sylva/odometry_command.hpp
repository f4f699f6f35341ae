#pragma once
// `sylva odometry INPUT --out DIR [--no-imu] [--config F] [--lidar-topic T --imu-topic T] [--mcap F]` (issues 4, 10): runs the LIO of
// D4.4 §2 over a sequence, writes trajectory.tum, trajectory.kitti and report.json.
#include <cstddef>
#include <string>

namespace sylva::app {

struct OdometryArgs {
  std::string input, out, config;
  std::string lidar_topic, imu_topic;  // ROS 2 bags: auto-detected by type when empty
  std::string mcap;                    // also write the results as a ROS 2 MCAP bag
  bool no_imu = false;
  std::size_t max_frames = 0;  // 0: all
  bool progress = false;
};

int run_odometry(const OdometryArgs& args);

}  // namespace sylva::app
