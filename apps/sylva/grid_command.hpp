#pragma once
// `sylva grid INPUT --out DIR [--poses odometry|gt|FILE] [--semantics labels|camera] [--config F]`
// (issue 9): the semantic-geometric grid of Overcoming Nature §IV-B..F over a sylva sequence;
// writes the final window's layers and the recorded merged map (.npy + .png) and report.json with
// the §VI-B metrics against the simulator's ground truth.
#include <string>

namespace sylva::app {

struct GridArgs {
  std::string input, out, config;
  std::string poses = "odometry";
  std::string semantics = "labels";  // the simulator's per-point labels, or "camera" (image-LiDAR fusion)
  int frames = 0;                    // 0: all
  bool progress = false;
};

int run_grid(const GridArgs& args);

}  // namespace sylva::app
