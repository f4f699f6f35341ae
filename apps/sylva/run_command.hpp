#pragma once
// `sylva run INPUT --out DIR [--poses odometry|gt] [--scores model|labels] [--model M] [--no-grid]
// [--config F] [--frames N]` (issue 7): the full system of D4.4 Fig. 2 on threads. Writes
// trajectory.tum, map.vdb, map.ply, traversability.png and report.json; Ctrl-C finishes the frames
// in flight and writes the outputs for what was processed.
#include <cstddef>
#include <string>

namespace sylva::app {

struct RunArgs {
  std::string input, out, config, model;
  std::string mcap;  // results as ROS 2 messages (issue 10), "" = none
  std::string poses = "odometry";  // odometry | gt
  std::string scores = "model";    // model | labels
  bool no_grid = false;
  std::size_t max_frames = 0;  // 0: all
  std::size_t queue_capacity = 2;
  bool progress = false;
};

int run_run(const RunArgs& args);

}  // namespace sylva::app
