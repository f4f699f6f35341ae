#include "lidar_input.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "sylva/core/error.hpp"
#include "sylva/eval/trajectory_metrics.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/kitti.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/ros/sequence_bag.hpp"

namespace sylva::app {
namespace fs = std::filesystem;
using nlohmann::json;

LidarInput open_lidar_input(const std::string& path, const std::string& lidar_topic, const std::string& imu_topic,
                            const std::string& command) {
  LidarInput in;
  const io::FileKind kind = io::detect_kind(path);
  if (kind == io::FileKind::SylvaSequence) {
    const io::SequenceMeta meta = io::read_sequence_meta(path);
    in.frames = std::size_t(meta.frames);
    in.load_scan = [path](std::size_t k) { return io::read_sequence_scan(path, int(k)).cloud; };
    in.period = 1.0 / meta.lidar.rate_hz;
    in.T_base_lidar = io::from_pose_array(meta.lidar.T_base_lidar);
    in.T_base_imu = io::from_pose_array(meta.imu.T_base_imu);
    const fs::path imu = fs::path(path) / "imu.csv";
    std::size_t reordered = 0;
    if (fs::exists(imu)) in.imu = io::read_imu_csv(imu.string(), &reordered);
    if (reordered)
      std::fprintf(stderr, "sylva: warning: %zu IMU samples out of time order in %s: sorted back\n", reordered, imu.c_str());
    const fs::path gt = fs::path(path) / "gt" / "poses_scan_end.tum";
    if (fs::exists(gt)) in.gt = gt.string();
  } else if (kind == io::FileKind::KittiSequence) {
    // KITTI: no IMU, no per-point time (scans are already deskewed by the dataset's tools).
    std::vector<std::string> scans;
    for (const auto& e : fs::directory_iterator(fs::path(path) / "velodyne"))
      if (e.path().extension() == ".bin") scans.push_back(e.path().string());
    std::sort(scans.begin(), scans.end());
    std::vector<double> stamps;
    const fs::path times = fs::path(path) / "times.txt";
    if (fs::exists(times)) stamps = io::read_kitti_times(times.string());
    in.frames = scans.size();
    in.load_scan = [scans, stamps, period = in.period](std::size_t k) {
      PointCloud c = io::read_kitti_bin(scans[k]).cloud;
      c.stamp = k < stamps.size() ? stamps[k] : double(k) * period;
      return c;
    };
  } else if (kind == io::FileKind::Mcap || kind == io::FileKind::Rosbag2) {
    // A ROS 2 bag: PointCloud2 scans, Imu samples and /tf_static extrinsics (sylva_ros).
    auto frames = std::make_shared<const ros::BagFrames>(ros::read_bag_frames(path, lidar_topic, imu_topic));
    for (const auto& note : frames->notes) std::fprintf(stderr, "sylva: note: %s\n", note.c_str());
    for (const auto& w : frames->warnings) std::fprintf(stderr, "sylva: warning: %s\n", w.c_str());
    in.frames = frames->scan_messages.size();
    in.load_scan = [frames](std::size_t k) { return ros::decode_scan(*frames, k); };
    if (in.frames > 1) in.period = (frames->scan_stamps.back() - frames->scan_stamps.front()) / double(in.frames - 1);
    in.imu = frames->imu;
    in.T_base_lidar = frames->T_base_lidar;
    in.T_base_imu = frames->T_base_imu;
  } else {
    throw Error(command + " reads a sylva sequence, a KITTI sequence directory or a ROS 2 bag, not a " +
                    io::to_string(kind),
                path);
  }
  if (in.frames == 0) throw Error("the sequence holds no scans", path);
  return in;
}

nlohmann::json odometry_metrics_block(const io::Trajectory& gt, const io::Trajectory& est) {
  eval::MetricsOptions opt;
  opt.align = eval::Alignment::SE3;
  const eval::TrajectoryMetrics m = eval::evaluate(gt, est, opt);
  const json j = eval::to_json(m);
  return {{"ate_rmse_m", j["ate_rmse_m"]},
                        {"rpe_percent", j["rpe_percent"]},
                        {"rpe_percent_by_length", j["rpe_percent_by_length"]},
                        {"path_length_m", j["path_length_m"]},
                        {"rpe_delta_m", j["rpe_delta_m"]},
                        {"rpe", j["rpe"]},
                        {"ate", j["ate"]}};
}

}  // namespace sylva::app
