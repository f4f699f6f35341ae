// The LiDAR-inertial odometry pipeline (D4.4 §2).
#include "sylva/odometry/odometry.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "sylva/core/error.hpp"
#include "sylva/odometry/deskew.hpp"
#include "sylva/odometry/preprocessing.hpp"

namespace sylva::odometry {
namespace {

// m/s^2: a kinematic acceleration (eq. 1) above this is a platform starting to move, not the
// accelerometer's noise and bias (0.02 m/s^2 per axis in our IMUs' specification sheets).
constexpr double kStillKinematicAcc = 0.1;

// A scan's points range-filtered in the LiDAR frame, then in the base frame (D4.4 §2.2: B =
// LiDAR frame from here on), with absolute times; a scan without times is instantaneous at stamp.
TimedPoints to_base_frame(const PointCloud& scan, const SE3& T_base_lidar, double min_range, double max_range) {
  const std::vector<std::size_t> idx = range_filter_indices(scan.xyz, min_range, max_range);
  TimedPoints f;
  f.points.resize(idx.size());
  f.times.resize(idx.size());
  f.start = f.end = scan.stamp;
  if (!idx.empty() && scan.has_time()) f.start = 1e300, f.end = -1e300;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    f.points[k] = T_base_lidar * scan.xyz[idx[k]];
    f.times[k] = scan.stamp + (scan.has_time() ? double(scan.time[idx[k]]) : 0.0);
    f.start = std::min(f.start, f.times[k]), f.end = std::max(f.end, f.times[k]);
  }
  return f;
}

}  // namespace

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
      integrate_samples_(config.imu_integration == "samples"),
      T_base_lidar_(T_base_lidar),
      T_base_imu_(T_base_imu),
      map_(config.voxel_size, config.max_range, config.max_points_per_voxel),
      adaptive_(config.initial_threshold, config.min_motion_th, config.max_range, config.min_threshold) {
  if (config.imu_integration != "samples" && config.imu_integration != "average")
    throw Error("odometry imu_integration must be samples or average", config.imu_integration);
}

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
  for (const auto& s : imu)
    if (s.t > last_imu_t_) imu_.push_back(s), last_imu_t_ = s.t;
  const TimedPoints frame = to_base_frame(scan, T_base_lidar_, config_.min_range, config_.max_range);
  if (poses_.empty()) return first_frame(frame.points, frame.start, frame.end);

  const Prediction prediction = predict(frame.end);
  Registered r = register_scan(frame, prediction);
  const RegistrationResult& reg = r.reg;
  update_state(prediction, reg.pose, frame.end, r.degeneracy);
  if (prediction.imu_used || map_update_due(reg.pose)) map_.update(r.merge, reg.pose), last_map_update_ = reg.pose;

  FrameResult out;
  out.pose = reg.pose;
  out.time = frame.end;
  out.start_time = frame.start;
  out.start_pose = r.start_pose;
  out.keypoints = std::move(r.keypoints);
  out.imu_used = prediction.imu_used;
  out.gravity_term = r.gravity;
  out.imu_gap = prediction.imu_gap;
  out.iterations = reg.iterations;
  out.correspondences = reg.correspondences;
  out.threshold = r.sigma;
  out.beta = reg.beta;
  out.degeneracy = r.degeneracy;
  poses_.push_back(reg.pose), times_.push_back(frame.end);
  while (!imu_.empty() && imu_.front().t < frame.end - 1.0) imu_.pop_front();
  return out;
}

// First frame: initialise and seed the map. Standstill assumed (no deskew needed).
FrameResult LidarInertialOdometry::first_frame(const std::vector<Eigen::Vector3d>& points, double t_start,
                                               double t_end) {
  FrameResult out;
  out.first_frame = true;
  out.time = t_end;
  out.start_time = t_start;
  initialise(t_end);
  const SE3 T0(initial_rotation_, Eigen::Vector3d::Zero());
  out.pose = out.start_pose = T0;
  auto [merge, keypoints] = double_downsample(points, config_.voxel_size);
  map_.update(merge, T0);
  last_map_update_ = T0;
  out.keypoints = std::move(keypoints);
  out.imu_used = config_.use_imu && standstill_at_start_;
  poses_.push_back(T0), times_.push_back(t_end);
  velocity_filter_.reset(T0.translation(), standstill_at_start_ ? 0.01 : 1.0);
  return out;
}

// D4.4 §2.2.1-2.2.2: deskew with the motion model (IMU, else constant velocity), double
// downsampling, ICP with the gravity term and the motion prior; LiDAR only, refine_lidar_only().
LidarInertialOdometry::Registered LidarInertialOdometry::register_scan(const TimedPoints& f, const Prediction& p) const {
  const double t_prev = times_.back();
  Registered r;
  std::tie(r.merge, r.keypoints) = double_downsample(deskew(f.points, f.times, p, f.end), config_.voxel_size);
  r.sigma = adaptive_.threshold();
  r.gravity = gravity_term(p);
  r.xi = p.xi;
  const bool refine = !p.imu_used && config_.lidar_only_deskew_iterations > 0 && f.end - t_prev > 1e-6;
  if (refine)
    refine_lidar_only(f, p, r);
  else
    r.reg = register_keypoints(r.keypoints, p, r.sigma, r.gravity);
  assess_and_hold(p, icp_options(refine ? fine_sigma(r.sigma) : r.sigma).max_correspondence_distance, r);
  // The pose at the first point, from the motion model (for redeskew()).
  r.start_pose = p.imu_used ? r.reg.pose * p.model.delta(f.end - t_prev).inverse() * p.model.delta(f.start - t_prev)
                            : r.reg.pose * SE3::exp((f.start - f.end) * r.xi);
  return r;
}

// LiDAR only (no IMU, or an IMU gap; issue 26). A walking sensor changes its yaw rate by up to
// 0.25 rad/s from one sweep to the next (gait sway, look-arounds): the constant-velocity deskew
// bends the scan by up to 1.4 deg and rigid ICP follows the bend (RPE 8 % on backpack-forest, as
// KISS-ICP's 9 %). So: a coarse registration (keypoints thinned by coarse_keypoint_factor, the
// adaptive sigma) from the prediction, then lidar_only_deskew_iterations times: deskew again with
// the registered rotation rate, register again from there with sigma <= fine_threshold (all the
// keypoints on the last pass, those thinned by refine_keypoint_factor before it: those passes only
// find the rate). The translation rate stays the prediction's: taking it from the registration
// too feeds the previous pose's error back into this one with gain about -1 (3 iterations
// diverged). docs/RESULTS.md "Odometry".
void LidarInertialOdometry::refine_lidar_only(const TimedPoints& f, const Prediction& p, Registered& r) const {
  const double dt = f.end - times_.back();
  const auto thinned = [&](const std::vector<Eigen::Vector3d>& keypoints, double factor) {
    return factor > 1.0 ? voxel_downsample(keypoints, factor * kKeypointVoxelFactor * config_.voxel_size) : keypoints;
  };
  r.reg = register_points(thinned(r.keypoints, config_.coarse_keypoint_factor), map_, p.pose, icp_options(r.sigma));
  Prediction q = p;
  const IcpOptions fine = icp_options(fine_sigma(r.sigma));
  for (int pass = 0; pass < config_.lidar_only_deskew_iterations; ++pass) {
    q.xi.tail<3>() = (poses_.back().so3().inverse() * r.reg.pose.so3()).log() / dt;  // registered rotation rate
    std::tie(r.merge, r.keypoints) = double_downsample(deskew(f.points, f.times, q, f.end), config_.voxel_size);
    const bool last = pass + 1 == config_.lidar_only_deskew_iterations;
    const int before = r.reg.iterations;
    r.reg = register_points(last ? r.keypoints : thinned(r.keypoints, config_.refine_keypoint_factor), map_,
                            r.reg.pose, fine);
    r.reg.iterations += before;
  }
  r.xi = q.xi;
}

// Issue 24: how well the scene constrained this registration; in a degenerate direction ICP's
// answer is whatever point-to-point matching slid to, so the motion prior's is kept (Zhang 2016).
void LidarInertialOdometry::assess_and_hold(const Prediction& p, double max_distance, Registered& r) const {
  if (!config_.degeneracy_check) return;
  DegeneracyOptions opt;
  opt.min_translation_ratio = config_.degeneracy_min_translation_ratio;
  opt.min_rotation_ratio = config_.degeneracy_min_rotation_ratio;
  const Eigen::Vector3d origin = r.reg.pose * T_base_lidar_.translation();
  r.degeneracy = assess_degeneracy(r.keypoints, map_, r.reg.pose, origin, max_distance, opt);
  // Standing still since the start, the scans repeat and ICP holds the pose even here.
  if (config_.degeneracy_hold && !still_so_far_) r.reg.pose = hold_degenerate_directions(r.reg.pose, p.pose, r.degeneracy);
}

// Motion from the last scan end to t_end: the IMU motion model (D4.4 §2.1, eq. 7-9) where the
// samples cover the interval without a gap, otherwise constant velocity from the last two poses.
LidarInertialOdometry::Prediction LidarInertialOdometry::predict(double t_end) const {
  Prediction p;
  const SE3 T_prev = poses_.back();
  const double t_prev = times_.back(), dt = t_end - t_prev;
  if (config_.use_imu) {
    const std::vector<ImuSample> samples(imu_.begin(), imu_.end());
    p.avg = average_imu(samples, t_prev, t_end, T_base_imu_, gyro_bias_);
    if (p.avg.valid && p.avg.max_gap_s <= config_.max_imu_gap_s) {
      p.imu_used = true;
      const Eigen::Vector3d v0_B = T_prev.so3().inverse() * velocity_N_;
      p.model = integrate_samples_
                    ? make_motion_model_from_samples(samples, t_prev, t_end, T_base_imu_, gyro_bias_, v0_B,
                                                     T_prev.so3(), config_.gravity)
                    : make_motion_model(p.avg, v0_B, T_prev.so3(), config_.gravity);
    } else {
      p.imu_gap = true;
    }
  }
  if (!p.imu_used && poses_.size() >= 2) {
    const double dtp = times_.back() - times_[times_.size() - 2];
    if (dtp > 1e-6) p.xi = (poses_[poses_.size() - 2].inverse() * T_prev).log() / dtp;
  }
  p.pose = p.imu_used ? T_prev * p.model.delta(dt) : T_prev * SE3::exp(dt * p.xi);
  return p;
}

// D4.4 §2.2.1, eq. 10: every point moved to the scan end t_end with the predicted motion.
std::vector<Eigen::Vector3d> LidarInertialOdometry::deskew(const std::vector<Eigen::Vector3d>& points,
                                                           const std::vector<double>& times, const Prediction& p,
                                                           double t_end) const {
  if (!config_.deskew) return points;
  if (p.imu_used) return deskew_imu(points, times, p.model, times_.back(), t_end);
  return deskew_constant_velocity(points, times, p.xi, t_end);
}

// Eq. 13 only while the kinematic acceleration is small: the accelerometer then measures gravity.
bool LidarInertialOdometry::gravity_term(const Prediction& p) const {
  return p.imu_used && config_.gravity_regularisation && p.model.acc_kin_B.norm() <= config_.gravity_max_kinematic_acc;
}

// D4.4 §2.2.2: point-to-point ICP of the keypoints to the local map from the predicted pose, with
// the adaptive threshold sigma, the gravity term and, with IMU, the motion prior.
RegistrationResult LidarInertialOdometry::register_keypoints(const std::vector<Eigen::Vector3d>& keypoints,
                                                             const Prediction& p, double sigma, bool gravity) const {
  const IcpOptions opt = icp_options(sigma);
  GravityPrior gp;
  gp.enabled = gravity;
  gp.acc_B = p.avg.acc_B;
  gp.g_N = Eigen::Vector3d(0, 0, -config_.gravity);
  gp.weight = config_.gravity_weight;
  MotionPrior prior;
  prior.enabled = p.imu_used;
  prior.T_pred = p.pose;
  prior.kappa_rotation = config_.prior_kappa_rotation;
  prior.kappa_translation = config_.prior_kappa_translation;
  return register_points(keypoints, map_, p.pose, opt, gp, prior);
}

// LiDAR only: the map takes a scan once the platform moved map_update_distance or turned
// map_update_angle since the last one it took. Updated every scan, the map's nearest points are the
// previous scan's own rings, and the registration follows that scan's error (docs/RESULTS.md).
bool LidarInertialOdometry::map_update_due(const SE3& pose) const {
  const SE3 d = last_map_update_.inverse() * pose;
  return d.translation().norm() >= config_.map_update_distance || d.so3().log().norm() >= config_.map_update_angle;
}

// KISS-ICP: correspondences within 3 sigma, Geman-McClure kernel scale sigma / 3.
IcpOptions LidarInertialOdometry::icp_options(double sigma) const {
  IcpOptions opt;
  opt.max_correspondence_distance = 3.0 * sigma;
  opt.kernel_scale = sigma / 3.0;
  opt.max_iterations = config_.max_num_iterations;
  opt.convergence_criterion = config_.convergence_criterion;
  return opt;
}

// After registration to `pose` at t_end: the adaptive threshold, the gyro bias and the velocity.
void LidarInertialOdometry::update_state(const Prediction& p, const SE3& pose, double t_end, const Degeneracy& deg) {
  const SE3 T_prev = poses_.back();
  const double t_prev = times_.back(), dt = t_end - t_prev;
  const SE3 motion = T_prev.inverse() * pose;
  adaptive_.update(p.pose.inverse() * pose, motion);
  // Still: the IMU says so (no rotation, no kinematic acceleration: ICP alone would miss a start
  // along a degenerate direction) and ICP does not contradict it where it can (in a degenerate
  // scene a still scan slides by centimetres along the weak direction).
  const bool icp_still = deg.degenerate || (motion.translation().norm() < 0.02 && motion.so3().log().norm() < 1e-3);
  still_so_far_ = still_so_far_ && p.imu_used && p.avg.omega_B.norm() < config_.standstill_gyro_th &&
                  p.model.acc_kin_B.norm() < kStillKinematicAcc && icp_still;
  if (still_so_far_ && config_.estimate_gyro_bias) {
    // Still standing since the start: the mean rate of every sample so far is the bias.
    for (const auto& s : imu_)
      if (s.t > t_prev && s.t <= t_end) bias_sum_ += s.gyro, ++bias_samples_;
    gyro_bias_ = bias_sum_ / double(bias_samples_);
  } else if (p.imu_used && config_.gyro_bias_gain > 0.0 && dt > 1e-6) {
    // The rotation ICP added to the gyro's prediction is, on average, minus the uncorrected gyro
    // bias times dt: a slow complementary estimate of the bias (the standstill one is noisy and
    // the bias wanders), without which the motion prior would drift in yaw.
    const Eigen::Vector3d r_B = (p.pose.so3().inverse() * pose.so3()).log();
    gyro_bias_ -= config_.gyro_bias_gain * (T_base_imu_.so3().inverse() * r_B) / dt;
  }
  if (p.imu_used && still_so_far_) {
    // Zero-velocity update while standing still since the start: otherwise the accelerometer's
    // bias, which ICP cannot see along a degenerate direction, would already be a velocity.
    velocity_filter_.reset(pose.translation(), 0.01);
    velocity_N_ = velocity_filter_.v = Eigen::Vector3d::Zero();
  } else if (p.imu_used) {
    velocity_filter_.predict(T_prev.so3() * p.model.acc_kin_B, dt, config_.velocity_accel_noise);
    Eigen::Vector3d measured = pose.translation();
    const bool held = config_.degeneracy_hold && deg.translation_degenerate;
    const Eigen::Vector3d& u = deg.weak_translation;
    // A held direction carries no measurement: the velocity along it is the accelerometer's alone.
    if (held) measured -= u * u.dot(measured - velocity_filter_.p);
    velocity_filter_.update(measured, config_.velocity_position_noise);
    if (held) velocity_filter_.p += u * u.dot(pose.translation() - velocity_filter_.p);  // stays on the pose
    velocity_N_ = velocity_filter_.v;
  } else if (dt > 1e-6) {
    // Without IMU (or across a gap): the mean velocity over the interval; the filter restarts from it.
    velocity_N_ = (pose.translation() - T_prev.translation()) / dt;
    velocity_filter_.reset(pose.translation(), 0.5);
    velocity_filter_.v = velocity_N_;
  }
}

}  // namespace sylva::odometry
