// A ROS 2 bag (MCAP or rosbag2 sqlite): PointCloud2 scans, Imu samples and the /tf_static extrinsics.
#include "sources.hpp"
#include "sylva/ros/sequence_bag.hpp"

namespace sylva::pipeline {

namespace {

class BagSource : public FrameSource {
 public:
  BagSource(const std::string& path, const SourceOptions& o)
      : frames_(ros::read_bag_frames(path, o.lidar_topic, o.imu_topic)) {
    info_.path = path;
    info_.kind = "ROS 2 bag";
    info_.frames = frames_.scan_messages.size();
    if (info_.frames > 1)
      info_.period = (frames_.scan_stamps.back() - frames_.scan_stamps.front()) / double(info_.frames - 1);
    info_.T_base_lidar = frames_.T_base_lidar;
    info_.T_base_imu = frames_.T_base_imu;
    info_.notes = frames_.notes;
    info_.warnings = frames_.warnings;
    imu_ = std::move(frames_.imu);
  }

  PointCloud read_scan(std::size_t k) const override { return ros::decode_scan(frames_, k); }

 private:
  ros::BagFrames frames_;
};

}  // namespace

std::unique_ptr<FrameSource> open_bag_source(const std::string& path, const SourceOptions& options) {
  return std::make_unique<BagSource>(path, options);
}

}  // namespace sylva::pipeline
