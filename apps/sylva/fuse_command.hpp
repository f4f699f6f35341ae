#pragma once
// `sylva fuse` (issue 8, Overcoming Nature §IV-A, §V-B): one scan + one segmentation + calibration
// -> fused.ply (every input point in input order with label and confidence), overlay.png and
// report.json; or every camera frame of a sylva sequence (ground-truth segmentation by default).
#include <string>

namespace sylva::app {

struct FuseArgs {
  std::string input;                // scan file (.ply .pcd .las .bin) or sylva sequence directory
  std::string image, labels, confidence, class_map, intrinsics, extrinsic, distortion, config, out;
  std::string segmentation = "files";  // ground-truth | files | opencv-dnn (sequence: ground-truth)
  std::string model, model_config, input_size = "512x512";
  std::string overlay_colour = "class";
  bool invert_extrinsic = false;
  int frames = 0;  // sequence: first N frames, 0 = all
  bool progress = false;
};

int run_fuse(const FuseArgs& args);

}  // namespace sylva::app
