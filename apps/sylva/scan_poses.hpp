#pragma once
// Base poses at each scan's first and last point time for the commands that map a sylva sequence
// (map, grid): the simulator's ground truth (`gt`), a TUM file of base poses, or sylva's LIO run
// on the scans as they are read (`odometry`; scans must then be passed in order).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sylva/core/imu_sample.hpp"
#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/odometry/odometry.hpp"

namespace sylva::app {

class ScanPoses {
 public:
  // Throws sylva::Error for a missing ground truth / empty trajectory.
  ScanPoses(const std::string& sequence_dir, const io::SequenceMeta& meta, const std::string& poses);
  // (T_world_base at the first point time, at the last point time) of the next scan.
  std::pair<SE3, SE3> next(const PointCloud& scan);
  bool odometry() const { return lio_.has_value(); }
  const std::vector<double>& odometry_ms() const { return odometry_ms_; }

 private:
  std::optional<io::Trajectory> trajectory_;
  std::optional<odometry::LidarInertialOdometry> lio_;
  std::vector<ImuSample> imu_;
  std::size_t imu_next_ = 0;
  std::vector<double> odometry_ms_;
};

// The simulator's base trajectory at the IMU rate (gt/poses_imu.tum), if the sequence has one.
std::optional<io::Trajectory> ground_truth_trajectory(const std::string& sequence_dir);

}  // namespace sylva::app
