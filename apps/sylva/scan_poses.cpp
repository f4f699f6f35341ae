#include "scan_poses.hpp"

#include <chrono>
#include <filesystem>

#include "sylva/core/error.hpp"
#include "sylva/map/scan_input.hpp"

namespace sylva::app {
namespace fs = std::filesystem;

std::optional<io::Trajectory> ground_truth_trajectory(const std::string& dir) {
  const fs::path gt = fs::path(dir) / "gt" / "poses_imu.tum";
  if (!fs::exists(gt)) return std::nullopt;
  return io::read_tum(gt.string());
}

ScanPoses::ScanPoses(const std::string& dir, const io::SequenceMeta& meta, const std::string& poses) {
  if (poses == "gt") {
    trajectory_ = ground_truth_trajectory(dir);
    if (!trajectory_) throw Error("--poses gt needs the simulator's ground truth", (fs::path(dir) / "gt" / "poses_imu.tum").string());
  } else if (poses == "odometry") {
    const fs::path imu_csv = fs::path(dir) / "imu.csv";
    if (fs::exists(imu_csv)) imu_ = io::read_imu_csv(imu_csv.string());
    odometry::OdometryConfig od_config;
    od_config.use_imu = !imu_.empty();
    lio_.emplace(od_config, io::from_pose_array(meta.lidar.T_base_lidar), io::from_pose_array(meta.imu.T_base_imu));
  } else {
    trajectory_ = io::read_tum(poses);
  }
  if (trajectory_ && trajectory_->empty()) throw Error("the trajectory holds no poses", poses);
}

std::pair<SE3, SE3> ScanPoses::next(const PointCloud& scan) {
  const auto [t_start, t_end] = map::scan_time_span(scan);
  if (!lio_)
    return {map::pose_at(trajectory_->stamps, trajectory_->poses, t_start),
            map::pose_at(trajectory_->stamps, trajectory_->poses, t_end)};
  std::vector<ImuSample> batch;
  while (imu_next_ < imu_.size() && imu_[imu_next_].t <= t_end + 1e-9) batch.push_back(imu_[imu_next_++]);
  const auto t0 = std::chrono::steady_clock::now();
  const odometry::FrameResult r = lio_->register_frame(scan, batch);
  odometry_ms_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  return {r.start_pose, r.pose};
}

}  // namespace sylva::app
