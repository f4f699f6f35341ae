#include "sylva/sim/imu.hpp"

#include <cmath>
#include <numbers>

#include "sylva/sim/random.hpp"

namespace sylva::sim {
namespace {

const Eigen::Vector3d kGravityN(0.0, 0.0, -kGravity);  // g^N

}  // namespace

ImuSimulator::ImuSimulator(const SE3& T_base_imu, double rate_hz, const ImuNoise& noise, std::uint64_t seed, double t0)
    : T_base_imu_(T_base_imu), rate_hz_(rate_hz), t0_(t0), rng_(seed) {
  // Discrete noise of the continuous model at sample period dt = 1/rate:
  // white noise std = density * sqrt(rate), bias random walk step std = rw * sqrt(dt).
  const double dt = 1.0 / rate_hz;
  gyro_white_ = noise.gyro_noise_density * std::sqrt(rate_hz);
  acc_white_ = noise.accel_noise_density * std::sqrt(rate_hz);
  gyro_walk_ = noise.gyro_bias_random_walk * std::sqrt(dt);
  acc_walk_ = noise.accel_bias_random_walk * std::sqrt(dt);
  b_g_ = rng_.normal3(noise.gyro_bias_initial_std);
  b_a_ = rng_.normal3(noise.accel_bias_initial_std);
}

std::vector<ImuSample> ImuSimulator::sample_until(const PlatformTrajectory& traj, double t1) {
  std::vector<ImuSample> out;
  const Eigen::Matrix3d R_BS = T_base_imu_.rotation();
  const Eigen::Vector3d& t_BS = T_base_imu_.translation();
  for (;; ++k_) {
    const double t = t0_ + static_cast<double>(k_) / rate_hz_;
    if (t >= t1) break;
    const MotionState s = traj.at(t);
    const Eigen::Matrix3d R_NB = s.pose.rotation();
    // Eq. 4 inverted: omega^S = R_BS^T omega^B.
    const Eigen::Vector3d omega_S = R_BS.transpose() * s.omega;
    // Eq. 5 (lever arm): kinematic acceleration of the IMU point, world frame.
    const Eigen::Vector3d a_imu_N =
        s.acceleration + R_NB * (s.alpha.cross(t_BS) + s.omega.cross(s.omega.cross(t_BS)));
    // Eq. 1: specific force a^S = a_*^S - g^S.
    const Eigen::Vector3d a_S = R_BS.transpose() * (R_NB.transpose() * (a_imu_N - kGravityN));

    ImuSample m;
    m.t = t;
    m.gyro = omega_S + b_g_ + rng_.normal3(gyro_white_);
    m.acc = a_S + b_a_ + rng_.normal3(acc_white_);
    out.push_back(m);
    b_g_ += rng_.normal3(gyro_walk_);
    b_a_ += rng_.normal3(acc_walk_);
  }
  return out;
}

std::vector<ImuSample> simulate_imu(const PlatformTrajectory& traj, const SE3& T_base_imu, double rate_hz,
                                    const ImuNoise& noise, std::uint64_t seed, double t0, double t1) {
  if (!(rate_hz > 0.0) || !(t1 > t0)) return {};
  ImuSimulator imu(T_base_imu, rate_hz, noise, seed, t0);
  return imu.sample_until(traj, t1);
}

}  // namespace sylva::sim
