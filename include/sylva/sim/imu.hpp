#pragma once
// IMU model (D4.4 eq. 1-5): specific force and angular rate of the true motion at
// the IMU's mounting point (lever arm included), plus white noise and bias random walk.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/imu_sample.hpp"
#include "sylva/core/lie.hpp"
#include "sylva/sim/random.hpp"
#include "sylva/sim/trajectory.hpp"

namespace sylva::sim {

// Continuous-time noise parameters of a typical MEMS IMU (defaults: Bosch BMI085-class,
// as in the Ouster OS1's internal IMU; see docs/formats.md).
struct ImuNoise {
  double gyro_noise_density = 2.4e-4;   // rad/s/sqrt(Hz)
  double accel_noise_density = 1.9e-3;  // m/s^2/sqrt(Hz)
  double gyro_bias_random_walk = 2.0e-5;   // rad/s^2/sqrt(Hz)
  double accel_bias_random_walk = 3.0e-4;  // m/s^3/sqrt(Hz)
  double gyro_bias_initial_std = 1.0e-3;   // rad/s
  double accel_bias_initial_std = 2.0e-2;  // m/s^2
  static ImuNoise none() { return {0, 0, 0, 0, 0, 0}; }
};

using sylva::ImuSample;  // core/imu_sample.hpp: t, acc (specific force), gyro, IMU frame

constexpr double kGravity = 9.81;  // g^N = (0, 0, -kGravity)

// The IMU as a running sensor: noise and bias state carried from call to call, so that a
// trajectory that grows while it is driven (sylva navigate) is sampled like one planned up front.
class ImuSimulator {
 public:
  ImuSimulator(const SE3& T_base_imu, double rate_hz, const ImuNoise& noise, std::uint64_t seed, double t0);
  // The samples at t0 + k/rate in [next, t1): the trajectory must cover them.
  std::vector<ImuSample> sample_until(const PlatformTrajectory& traj, double t1);

 private:
  SE3 T_base_imu_;
  double rate_hz_, t0_, gyro_white_, acc_white_, gyro_walk_, acc_walk_;
  std::size_t k_ = 0;
  Rng rng_;
  Eigen::Vector3d b_g_, b_a_;
};

// Samples at t0, t0 + 1/rate, ... < t1. T_base_imu is the IMU pose in the base frame.
std::vector<ImuSample> simulate_imu(const PlatformTrajectory& traj, const SE3& T_base_imu, double rate_hz,
                                    const ImuNoise& noise, std::uint64_t seed, double t0, double t1);

}  // namespace sylva::sim
