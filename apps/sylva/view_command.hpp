#pragma once
// `sylva view DIR [--port P]` (issue 11): serves on 127.0.0.1 the 3D viewer page (web/, three.js
// from npm) and DIR's outputs as compact data: the map's voxel centres with traversability and
// occupancy (decimated to --max-points), the trajectory with the ground truth, the grid layers as
// height fields. Ctrl-C (or SIGTERM) stops it cleanly.
#include <cstddef>
#include <string>

namespace sylva::app {

struct ViewArgs {
  std::string dir;
  int port = 8080;                  // 0: any free port (printed)
  std::string web;                  // the page's folder; default: viewer/ beside the binary (the build's copy of web/)
  std::size_t max_points = 400000;  // level of detail: points sent at most
};

int run_view(const ViewArgs& args);

}  // namespace sylva::app
