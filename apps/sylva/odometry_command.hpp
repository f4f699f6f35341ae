#pragma once
// `sylva odometry INPUT --out DIR [--no-imu] [--config F]` (issue 4): runs the LIO of
// D4.4 §2 over a sequence, writes trajectory.tum, trajectory.kitti and report.json.
#include <cstddef>
#include <string>

namespace sylva::app {

struct OdometryArgs {
  std::string input, out, config;
  bool no_imu = false;
  std::size_t max_frames = 0;  // 0: all
  bool progress = false;
};

int run_odometry(const OdometryArgs& args);

}  // namespace sylva::app
