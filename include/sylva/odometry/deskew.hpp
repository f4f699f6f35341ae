#pragma once
// IMU motion model (D4.4 eq. 1-9), scan averaging (§2.2.1), deskewing (eq. 10),
// constant-velocity deskewing (KISS-ICP) and re-deskewing by se(3) interpolation (§3).
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/imu_sample.hpp"
#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"

namespace sylva::odometry {

// IMU measurements averaged over an interval and moved to the base frame.
struct ImuAverage {
  bool valid = false;       // at least one sample in the interval
  std::size_t samples = 0;
  double max_gap_s = 0.0;   // largest gap between samples (interval ends included)
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();  // eq. 4
  Eigen::Vector3d acc_B = Eigen::Vector3d::Zero();    // specific force at the base origin, eq. 5
  // Mean over the samples of exp(omega_B (t_i - t0))^T: turns R_NB(t0)^T g^N into the mean gravity
  // in the rotating base frame, so that a constant-rate turn on a tilted base stays exact.
  Eigen::Matrix3d mean_rotation_T = Eigen::Matrix3d::Identity();
};

// Averages the samples with t in [t0, t1] (D4.4 §2.2.1), subtracting gyro_bias (IMU frame),
// and applies eq. 4-5 with T_base_imu = T^B_S; the angular acceleration of eq. 5 is the
// least-squares slope of the rate over the interval.
ImuAverage average_imu(const std::vector<ImuSample>& samples, double t0, double t1, const SE3& T_base_imu,
                       const Eigen::Vector3d& gyro_bias = Eigen::Vector3d::Zero());

// Eq. 7 with constant kinematic acceleration and angular rate in the base frame at the origin
// time: T(0, dt) = [exp(omega dt), v0 dt + 1/2 a dt^2] (the base at dt seen from the base at 0).
// With `knots` (make_motion_model_from_samples), delta() follows the integrated samples instead:
// piecewise constant rate and kinematic acceleration between samples.
struct ImuMotionModel {
  Eigen::Vector3d v0_B = Eigen::Vector3d::Zero();     // base velocity at the origin time, base frame
  Eigen::Vector3d acc_kin_B = Eigen::Vector3d::Zero();  // a_* (eq. 1: a_* = a + g^B), mean over the interval
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();
  struct Knot {
    double dt;                  // since the origin time
    SE3 T;                      // base at dt seen from the base at 0
    Eigen::Vector3d v;          // velocity at dt, origin frame
    Eigen::Vector3d omega, acc; // rate (body) and kinematic acceleration (origin frame) until the next knot
  };
  std::vector<Knot> knots;      // ascending dt, knots[0].dt = 0
  SE3 delta(double dt) const;
};

// The model from averaged IMU: a_* = a^B + mean(R_NB(t_i))^T g^N (eq. 1), with R_NB the base
// orientation at the origin time t0 of the average.
ImuMotionModel make_motion_model(const ImuAverage& imu, const Eigen::Vector3d& v0_B, const SO3& R_NB,
                                 double gravity = 9.81);

// Integrates every sample in [t0, t1] (bias-corrected rate, lever-arm-compensated specific force
// as eq. 4-5, gravity from R_NB at t0 rotated along) instead of averaging them: a backpack's gait
// turns the sensor by ~0.2 deg within one sweep and back, which a constant rate cannot follow
// (measured: 7 cm deskew error at 20 m, docs/RESULTS.md). acc_kin_B and omega_B are the means.
ImuMotionModel make_motion_model_from_samples(const std::vector<ImuSample>& samples, double t0, double t1,
                                              const SE3& T_base_imu, const Eigen::Vector3d& gyro_bias,
                                              const Eigen::Vector3d& v0_B, const SO3& R_NB, double gravity = 9.81);

// Deskews every point to t_ref (eq. 10): p(t_ref) = T(t_ref, t_i) p_i with
// T(t_ref, t_i) = delta(t_ref - t_origin)^-1 delta(t_i - t_origin). times are absolute seconds.
std::vector<Eigen::Vector3d> deskew_imu(const std::vector<Eigen::Vector3d>& points,
                                        const std::vector<double>& times, const ImuMotionModel& model,
                                        double t_origin, double t_ref);

// Constant body twist xi (per second, [rho; phi]) deskew to t_ref: p = exp((t_i - t_ref) xi) p_i (KISS-ICP).
std::vector<Eigen::Vector3d> deskew_constant_velocity(const std::vector<Eigen::Vector3d>& points,
                                                      const std::vector<double>& times, const Vector6d& xi,
                                                      double t_ref);

// D4.4 §3: re-deskews a scan (base frame, times relative to scan.stamp) with the optimised base poses
// T_start (at t_start) and T_end (at t_end) by se(3) interpolation, keeping the points whose range
// from the sensor origin (sensor_origin_B, base frame) is within [min_range, max_range].
// The result is in the base frame at t_end, with all fields of the kept points; `kept` (optional)
// receives the input index of each output point.
PointCloud redeskew(const PointCloud& scan_B, const SE3& T_start, double t_start, const SE3& T_end, double t_end,
                    double min_range, double max_range,
                    const Eigen::Vector3d& sensor_origin_B = Eigen::Vector3d::Zero(),
                    std::vector<std::uint32_t>* kept = nullptr);

// What a scan is in the world frame: points, their classes, the sensor origin at the scan end.
struct WorldScan {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::uint16_t> labels;  // empty when the scan has none
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
};

// D4.4 §3: a LiDAR-frame scan re-deskewed with the base poses T_start at its first and T_end at its
// last point time (redeskew above), points closer than min_range to the sensor dropped, then moved
// to the world frame (evaluation truth, label transfer).
WorldScan world_scan(const PointCloud& scan_L, const SE3& T_base_lidar, const SE3& T_start, const SE3& T_end,
                     double min_range);

}  // namespace sylva::odometry
