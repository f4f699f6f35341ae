#pragma once
// The pose stage: base poses at each scan's first and last point time, from sylva's LiDAR-inertial
// odometry (D4.4 §2), from a trajectory (the simulator's ground truth or a TUM file of base poses),
// or none; then the one re-deskew of the scan with those poses (D4.4 §3) that every point stage
// after it consumes (Frame::cloud).
#include <memory>
#include <optional>

#include "sylva/io/trajectory.hpp"
#include "sylva/odometry/config.hpp"
#include "sylva/odometry/odometry.hpp"
#include "sylva/pipeline/frame_source.hpp"
#include "sylva/pipeline/stage.hpp"

namespace sylva::pipeline {

class OdometryStage : public Stage {
 public:
  struct Options {
    bool make_cloud = true;   // fill Frame::cloud for later stages (false: poses only, `sylva odometry`)
    double min_range = 0.0;   // m from the sensor; closer points leave the cloud (with poses)
    bool keep_scan = true;    // without poses: false moves the scan into the cloud (nothing reads it later)
  };
  // LiDAR-inertial odometry on the frames' scans and IMU samples.
  static std::unique_ptr<OdometryStage> lio(const odometry::OdometryConfig& config, const SourceInfo& source, Options o);
  // Poses interpolated in se(3) from a base trajectory.
  static std::unique_ptr<OdometryStage> trajectory(io::Trajectory poses, const SourceInfo& source, Options o);
  // No poses: the cloud is the scan as recorded (classification of single scans, fusion without motion).
  static std::unique_ptr<OdometryStage> none(Options o);

  StageId id() const override { return StageId::Odometry; }
  void process(Frame& frame) override;
  const odometry::LidarInertialOdometry* odometry() const { return lio_ ? &*lio_ : nullptr; }
  bool uses_imu() const { return use_imu_; }

 private:
  explicit OdometryStage(Options o) : options_(o) {}
  void make_cloud(Frame& f) const;

  Options options_;
  SE3 T_base_lidar_;
  bool use_imu_ = false;
  std::optional<odometry::LidarInertialOdometry> lio_;
  std::optional<io::Trajectory> trajectory_;
};

}  // namespace sylva::pipeline
