#pragma once
// One camera frame of a sylva sequence (docs/formats.md) ready for fuse(): the scan moved to the
// image time, the camera model, T_camera_lidar and the images the back ends read.
#include <functional>
#include <string>
#include <vector>

#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/fusion/fusion.hpp"
#include "sylva/fusion/segmentation.hpp"
#include "sylva/io/sequence.hpp"

namespace sylva::fusion {

struct SequenceFrame {
  PointCloud scan;        // LiDAR frame at t_image (or as recorded when no poses are given)
  double t_image = 0.0;   // camera/times.csv
  SE3 T_camera_lidar;     // T_base_camera^-1 T_base_lidar
  CameraModel camera;
  CameraFrame images;     // rgb and label_image (the simulator's ground truth)
};

CameraModel camera_model(const io::CameraMeta& meta);
// camera/times.csv; throws sylva::Error naming the file.
std::vector<double> read_camera_times(const std::string& dir);

// T_world_base(t) moves the points to the image time (§IV-A); empty: the scan as recorded.
// Throws sylva::Error when the sequence has no camera.
SequenceFrame load_sequence_frame(const std::string& dir, const io::SequenceMeta& meta, int index,
                                  const std::vector<double>& camera_times,
                                  const std::function<SE3(double)>& T_world_base = {});

}  // namespace sylva::fusion
