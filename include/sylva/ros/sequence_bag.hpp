#pragma once
// Between sylva's own recording format and ROS 2 bags: a sylva sequence written as an
// MCAP bag, and the frames (scans, IMU, extrinsics) of any bag read back for odometry.
#include <string>
#include <vector>

#include "sylva/core/imu_sample.hpp"
#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/ros/pointcloud2.hpp"

namespace sylva::ros {

// Topic and frame names of a bag written from a sequence (docs/formats.md).
inline constexpr const char* kLidarTopic = "/sylva/lidar/points";
inline constexpr const char* kImuTopic = "/sylva/imu";
inline constexpr const char* kBaseFrame = "base_link";
inline constexpr const char* kLidarFrame = "lidar";
inline constexpr const char* kImuFrame = "imu";

struct SequenceBagSummary {
  std::size_t scans = 0, points = 0, imu_samples = 0;
};

// /sylva/lidar/points (PointCloud2, `t` uint32 ns or float `time`), /sylva/imu (Imu) and
// /tf_static (base_link -> lidar, base_link -> imu from sequence.yaml); zstd chunks.
SequenceBagSummary write_sequence_bag(const std::string& sequence_dir, const std::string& mcap_path,
                                      TimeField time = TimeField::OusterNs);

struct BagFrames {
  std::string lidar_topic, imu_topic;
  std::vector<std::string> scan_messages;  // raw CDR PointCloud2, in stamp order
  std::vector<double> scan_stamps;
  std::vector<ImuSample> imu;              // in time order
  SE3 T_base_lidar, T_base_imu;            // from /tf_static; identity when absent there
  std::string base_frame, lidar_frame, imu_frame;
  std::vector<std::string> notes;          // what was assumed (e.g. no /tf_static entry)
  std::vector<std::string> warnings;       // damaged messages skipped, a topic that stops early
};

// Topics by name, or auto-detected by type (one candidate; several is an error listing them).
// A bag without a PointCloud2 topic is an error; one without Imu gives no IMU samples.
BagFrames read_bag_frames(const std::string& bag_path, const std::string& lidar_topic = {},
                          const std::string& imu_topic = {});
PointCloud decode_scan(const BagFrames& frames, std::size_t k);

}  // namespace sylva::ros
