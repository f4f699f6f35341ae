#pragma once
// `sylva map INPUT --out DIR [--poses odometry|gt|FILE] [--config F]` (issue 6): the VDB
// occupancy + traversability map of D4.4 §4 over a sylva sequence; writes map.vdb, map.ply
// (the traversability classified point cloud) and report.json.
#include <string>

namespace sylva::app {

struct MapArgs {
  std::string input, out, config;
  std::string poses = "odometry";  // "odometry" (sylva's LIO), "gt" (simulator) or a TUM file of base poses
  int frames = 0;                  // 0: all
  bool progress = false;
};

int run_map(const MapArgs& args);

}  // namespace sylva::app
