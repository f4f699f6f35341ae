// The LiDAR-inertial odometry pipeline (D4.4 §2).
#include "sylva/odometry/odometry.hpp"

#include <algorithm>
#include <cmath>

#include "sylva/odometry/deskew.hpp"
#include "sylva/odometry/preprocessing.hpp"

namespace sylva::odometry {

SO3 gravity_aligned_rotation(const Eigen::Vector3d& a) {
  // Specific force at rest in the base frame is R^T (0, 0, g) (eq. 1 with a_* = 0), so
  // roll = atan2(a_y, a_z), pitch = atan2(-a_x, |a_yz|), yaw = 0; R = Ry(pitch) Rx(roll).
  const double roll = std::atan2(a.y(), a.z());
  const double pitch = std::atan2(-a.x(), std::hypot(a.y(), a.z()));
  return SO3::from_rpy(roll, pitch, 0.0);
}

LidarInertialOdometry::LidarInertialOdometry(const OdometryConfig& config, const SE3& T_base_lidar,
                                             const SE3& T_base_imu)
    : config_(config),
      T_base_lidar_(T_base_lidar),
      T_base_imu_(T_base_imu),
      map_(config.voxel_size, config.max_range, config.max_points_per_voxel),
      adaptive_(config.initial_threshold, config.min_motion_th, config.max_range, config.min_threshold) {}

void LidarInertialOdometry::initialise(double t_end) {
  // Standstill initialisation: gravity direction (roll, pitch) and gyro bias from the
  // samples up to the first scan end. The position and yaw are the origin.
  initialised_ = true;
  if (!config_.use_imu) return;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const auto& s : imu_)
    if (s.t <= t_end) a += s.acc, w += s.gyro, ++n;
  if (n == 0) return;
  a /= double(n), w /= double(n);
  const Eigen::Vector3d a_B = T_base_imu_.so3() * a;
  const bool still = w.norm() < config_.standstill_gyro_th && std::abs(a.norm() - config_.gravity) < config_.standstill_acc_th;
  initial_rotation_ = gravity_aligned_rotation(a_B);
  if (still && config_.estimate_gyro_bias) gyro_bias_ = w, bias_sum_ = w * double(n), bias_samples_ = n;
  standstill_at_start_ = still;
  still_so_far_ = still;
}

FrameResult LidarInertialOdometry::register_frame(const PointCloud& scan, const std::vector<ImuSample>& imu) {
  FrameResult out;
  for (const auto& s : imu)
    if (s.t > last_imu_t_) imu_.push_back(s), last_imu_t_ = s.t;

  // Range filter in the LiDAR frame, then to the base frame (D4.4 §2.2: B = LiDAR frame from here on).
  const std::vector<std::size_t> idx = range_filter_indices(scan.xyz, config_.min_range, config_.max_range);
  std::vector<Eigen::Vector3d> pts(idx.size());
  std::vector<double> t(idx.size());
  double t_start = scan.stamp, t_end = scan.stamp;
  if (!idx.empty() && scan.has_time()) t_start = 1e300, t_end = -1e300;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    pts[k] = T_base_lidar_ * scan.xyz[idx[k]];
    t[k] = scan.stamp + (scan.has_time() ? double(scan.time[idx[k]]) : 0.0);
    t_start = std::min(t_start, t[k]), t_end = std::max(t_end, t[k]);
  }
  out.time = t_end;
  out.start_time = t_start;

  if (poses_.empty()) {
    // First frame: initialise and seed the map. Standstill assumed (no deskew needed).
    out.first_frame = true;
    initialise(t_end);
    const SE3 T0(initial_rotation_, Eigen::Vector3d::Zero());
    out.pose = out.start_pose = T0;
    out.deskewed = pts;
    auto [merge, keypoints] = double_downsample(pts, config_.voxel_size);
    map_.update(merge, T0);
    out.keypoints = std::move(keypoints);
    out.imu_used = config_.use_imu && standstill_at_start_;
    poses_.push_back(T0), times_.push_back(t_end);
    velocity_filter_.reset(T0.translation(), standstill_at_start_ ? 0.01 : 1.0);
    return out;
  }

  const SE3 T_prev = poses_.back();
  const double t_prev = times_.back();
  const double dt = t_end - t_prev;

  // Prediction and deskew: IMU motion model (eq. 7-10) or constant velocity.
  ImuAverage avg;
  ImuMotionModel model;
  Vector6d xi = Vector6d::Zero();  // body twist per second (constant velocity)
  if (config_.use_imu) {
    const std::vector<ImuSample> samples(imu_.begin(), imu_.end());
    avg = average_imu(samples, t_prev, t_end, T_base_imu_, gyro_bias_);
    if (avg.valid && avg.max_gap_s <= config_.max_imu_gap_s) {
      out.imu_used = true;
      const Eigen::Vector3d v0_B = T_prev.so3().inverse() * velocity_N_;
      model = config_.imu_integration == "samples"
                  ? make_motion_model_from_samples(samples, t_prev, t_end, T_base_imu_, gyro_bias_, v0_B, T_prev.so3(),
                                                   config_.gravity)
                  : make_motion_model(avg, v0_B, T_prev.so3(), config_.gravity);
    } else {
      out.imu_gap = true;
    }
  }
  if (!out.imu_used && poses_.size() >= 2) {
    const double dtp = times_.back() - times_[times_.size() - 2];
    if (dtp > 1e-6) xi = (poses_[poses_.size() - 2].inverse() * T_prev).log() / dtp;
  }
  const SE3 T_pred = out.imu_used ? T_prev * model.delta(dt) : T_prev * SE3::exp(dt * xi);
  if (!config_.deskew) out.deskewed = pts;
  else if (out.imu_used) out.deskewed = deskew_imu(pts, t, model, t_prev, t_end);
  else out.deskewed = deskew_constant_velocity(pts, t, xi, t_end);

  // Double downsampling and registration (D4.4 §2.2.2, eq. 11-16).
  auto [merge, keypoints] = double_downsample(out.deskewed, config_.voxel_size);
  const double sigma = adaptive_.threshold();
  IcpOptions opt;
  opt.max_correspondence_distance = 3.0 * sigma;
  opt.kernel_scale = sigma / 3.0;
  opt.max_iterations = config_.max_num_iterations;
  opt.convergence_criterion = config_.convergence_criterion;
  GravityPrior gp;
  gp.enabled = out.imu_used && config_.gravity_regularisation &&
               model.acc_kin_B.norm() <= config_.gravity_max_kinematic_acc;
  gp.acc_B = avg.acc_B;
  gp.g_N = Eigen::Vector3d(0, 0, -config_.gravity);
  gp.weight = config_.gravity_weight;
  MotionPrior prior;
  prior.enabled = out.imu_used;
  prior.T_pred = T_pred;
  prior.kappa_rotation = config_.prior_kappa_rotation;
  prior.kappa_translation = config_.prior_kappa_translation;
  const RegistrationResult reg = register_points(keypoints, map_, T_pred, opt, gp, prior);

  const SE3 motion = T_prev.inverse() * reg.pose;
  adaptive_.update(T_pred.inverse() * reg.pose, motion);
  still_so_far_ = still_so_far_ && out.imu_used && avg.omega_B.norm() < config_.standstill_gyro_th &&
                  motion.translation().norm() < 0.01 && motion.so3().log().norm() < 1e-3;
  if (still_so_far_ && config_.estimate_gyro_bias) {
    // Still standing since the start: the mean rate of every sample so far is the bias.
    for (const auto& s : imu_)
      if (s.t > t_prev && s.t <= t_end) bias_sum_ += s.gyro, ++bias_samples_;
    gyro_bias_ = bias_sum_ / double(bias_samples_);
  } else if (out.imu_used && config_.gyro_bias_gain > 0.0 && dt > 1e-6) {
    // The rotation ICP added to the gyro's prediction is, on average, minus the uncorrected gyro
    // bias times dt: a slow complementary estimate of the bias (the standstill one is noisy and
    // the bias wanders), without which the motion prior would drift in yaw.
    const Eigen::Vector3d r_B = (T_pred.so3().inverse() * reg.pose.so3()).log();
    gyro_bias_ -= config_.gyro_bias_gain * (T_base_imu_.so3().inverse() * r_B) / dt;
  }
  if (out.imu_used) {
    velocity_filter_.predict(T_prev.so3() * model.acc_kin_B, dt, config_.velocity_accel_noise);
    velocity_filter_.update(reg.pose.translation(), config_.velocity_position_noise);
    velocity_N_ = velocity_filter_.v;
  } else if (dt > 1e-6) {
    // Without IMU (or across a gap): the mean velocity over the interval; the filter restarts from it.
    velocity_N_ = (reg.pose.translation() - T_prev.translation()) / dt;
    velocity_filter_.reset(reg.pose.translation(), 0.5);
    velocity_filter_.v = velocity_N_;
  }
  map_.update(merge, reg.pose);

  out.pose = reg.pose;
  out.start_pose = out.imu_used ? reg.pose * model.delta(dt).inverse() * model.delta(t_start - t_prev)
                                : reg.pose * SE3::exp((t_start - t_end) * xi);
  out.keypoints = std::move(keypoints);
  out.iterations = reg.iterations;
  out.correspondences = reg.correspondences;
  out.threshold = sigma;
  out.beta = reg.beta;
  out.gravity_term = gp.enabled;
  poses_.push_back(reg.pose), times_.push_back(t_end);
  while (!imu_.empty() && imu_.front().t < t_end - 1.0) imu_.pop_front();
  return out;
}

}  // namespace sylva::odometry
