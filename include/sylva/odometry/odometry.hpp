#pragma once
// The LiDAR-inertial odometry pipeline of D4.4 §2 (KISS-ICP layout): predict with the
// IMU motion model (or constant velocity), deskew, downsample twice, register to the
// local map with the gravity term, update the map.
#include <algorithm>
#include <cstddef>
#include <deque>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/imu_sample.hpp"
#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/odometry/config.hpp"
#include "sylva/odometry/degeneracy.hpp"
#include "sylva/odometry/deskew.hpp"
#include "sylva/odometry/registration.hpp"
#include "sylva/odometry/velocity_filter.hpp"
#include "sylva/odometry/voxel_hash_map.hpp"

namespace sylva::odometry {

struct FrameResult {
  SE3 pose;                  // T^N_B at scan end
  double time = 0.0;         // scan end: stamp + last point time (absolute seconds)
  double start_time = 0.0;   // first point time
  SE3 start_pose;            // T^N_B at the first point (from the motion model), for redeskew()
  std::vector<Eigen::Vector3d> keypoints;  // registration keypoints Q, base frame
  bool imu_used = false;     // prediction and deskew from the IMU motion model
  bool gravity_term = false; // eq. 13 was applied (IMU used, |a_*| small)
  bool imu_gap = false;      // warning: IMU wanted but missing / gappy: constant velocity used
  bool first_frame = false;
  int iterations = 0;
  std::size_t correspondences = 0;
  double threshold = 0.0;    // adaptive correspondence threshold used
  double beta = 0.0;         // eq. 15
  Degeneracy degeneracy;     // of the final registration (issue 24)
};

// A scan's points in the base frame with absolute times, range-filtered (register_frame's input).
struct TimedPoints {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> times;
  double start = 0.0, end = 0.0;  // first and last point time
};

class LidarInertialOdometry {
 public:
  // T_base_lidar, T_base_imu: sensor poses in the base frame (extrinsics, eq. 3).
  LidarInertialOdometry(const OdometryConfig& config, const SE3& T_base_lidar, const SE3& T_base_imu);

  // scan: LiDAR frame, per-point time relative to scan.stamp (a scan without times is
  // treated as instantaneous at stamp). imu: the samples since the previous call (any
  // overlap with earlier ones is ignored). Returns the base pose at scan end.
  FrameResult register_frame(const PointCloud& scan, const std::vector<ImuSample>& imu);

  const std::vector<SE3>& poses() const { return poses_; }
  const std::vector<double>& times() const { return times_; }
  const VoxelHashMap& local_map() const { return map_; }
  const OdometryConfig& config() const { return config_; }
  bool initialised() const { return initialised_; }
  const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }

 private:
  struct Prediction {  // motion from the last scan end to this one's
    bool imu_used = false, imu_gap = false;
    ImuAverage avg;                  // mean IMU measurements over the interval
    ImuMotionModel model;            // with IMU (eq. 7-9)
    Vector6d xi = Vector6d::Zero();  // without: constant body twist per second
    SE3 pose;                        // predicted T^N_B at scan end
  };
  struct Registered {  // one scan registered: what the map, the result and the state need
    RegistrationResult reg;
    std::vector<Eigen::Vector3d> merge, keypoints;  // deskewed as registered
    SE3 start_pose;                                 // T^N_B at the first point
    Vector6d xi = Vector6d::Zero();                 // without IMU: the body twist the final deskew used
    double sigma = 0.0;                             // adaptive threshold used
    bool gravity = false;                           // eq. 13 applied
    Degeneracy degeneracy;
  };
  // register_frame() steps, in order.
  void initialise(double t_end);
  FrameResult first_frame(const std::vector<Eigen::Vector3d>& points, double t_start, double t_end);
  Prediction predict(double t_end) const;
  std::vector<Eigen::Vector3d> deskew(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& times,
                                      const Prediction& prediction, double t_end) const;
  bool gravity_term(const Prediction& prediction) const;
  Registered register_scan(const TimedPoints& frame, const Prediction& prediction) const;
  void refine_lidar_only(const TimedPoints& frame, const Prediction& prediction, Registered& r) const;
  void assess_and_hold(const Prediction& prediction, double max_distance, Registered& r) const;
  IcpOptions icp_options(double sigma) const;
  // LiDAR only: the threshold of refine_lidar_only's re-deskew passes.
  double fine_sigma(double sigma) const { return std::min(sigma, config_.fine_threshold); }
  bool map_update_due(const SE3& pose) const;
  RegistrationResult register_keypoints(const std::vector<Eigen::Vector3d>& keypoints, const Prediction& prediction,
                                        double sigma, bool gravity) const;
  void update_state(const Prediction& prediction, const SE3& pose, double t_end, const Degeneracy& degeneracy);

  OdometryConfig config_;
  bool integrate_samples_;  // config_.imu_integration, decided once (not a string compare per scan)
  SE3 T_base_lidar_, T_base_imu_;
  VoxelHashMap map_;
  AdaptiveThreshold adaptive_;
  std::vector<SE3> poses_;
  std::vector<double> times_;
  std::deque<ImuSample> imu_;  // buffered samples, oldest first
  double last_imu_t_ = -1e300;
  bool initialised_ = false;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_N_ = Eigen::Vector3d::Zero();  // base velocity at the last scan end
  SE3 last_map_update_;                // pose of the last scan the map took
  VelocityFilter velocity_filter_;                          // with IMU: velocity_N_ from here
  SO3 initial_rotation_;
  bool standstill_at_start_ = false;
  bool still_so_far_ = false;  // standing still since the first scan: the bias is the mean rate
  Eigen::Vector3d bias_sum_ = Eigen::Vector3d::Zero();
  std::size_t bias_samples_ = 0;
};

// Roll and pitch (yaw 0) so that R a_mean = -g^N, i.e. R maps the mean specific force to +z.
SO3 gravity_aligned_rotation(const Eigen::Vector3d& acc_mean);

}  // namespace sylva::odometry
