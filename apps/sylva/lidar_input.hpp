#pragma once
// What the odometry (and `sylva run`) needs of a recording, whatever its format: a sylva sequence,
// a KITTI sequence directory or a ROS 2 bag. New readers (pcap) add a branch to open_lidar_input.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sylva/core/imu_sample.hpp"
#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/io/trajectory.hpp"

namespace sylva::app {

struct LidarInput {
  std::size_t frames = 0;
  std::function<PointCloud(std::size_t)> load_scan;  // scan k with `stamp` set, in order
  double period = 0.1;
  std::vector<ImuSample> imu;
  SE3 T_base_lidar, T_base_imu;
  std::string gt;  // TUM ground truth at scan ends, if any
};

// Throws sylva::Error ("<command> reads a sylva sequence, ...") for other inputs or no scans.
LidarInput open_lidar_input(const std::string& path, const std::string& lidar_topic, const std::string& imu_topic,
                            const std::string& command);

// The report's "odometry" block (docs/ARCHITECTURE.md): ATE after SE(3) alignment, RPE, path length.
nlohmann::json odometry_metrics_block(const io::Trajectory& gt, const io::Trajectory& est);

}  // namespace sylva::app
