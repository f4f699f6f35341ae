#include "sylva/sim/imu.hpp"

#include <cmath>
#include <numbers>

#include "sylva/sim/random.hpp"

namespace sylva::sim {
namespace {

const Eigen::Vector3d kGravityN(0.0, 0.0, -kGravity);  // g^N

}  // namespace

std::vector<ImuSample> simulate_imu(const PlatformTrajectory& traj, const SE3& T_base_imu, double rate_hz,
                                    const ImuNoise& noise, std::uint64_t seed, double t0, double t1) {
  std::vector<ImuSample> out;
  if (!(rate_hz > 0.0) || !(t1 > t0)) return out;
  Rng rng(seed);
  const Eigen::Matrix3d R_BS = T_base_imu.rotation();
  const Eigen::Vector3d& t_BS = T_base_imu.translation();

  // Discrete noise of the continuous model at sample period dt = 1/rate:
  // white noise std = density * sqrt(rate), bias random walk step std = rw * sqrt(dt).
  const double dt = 1.0 / rate_hz;
  const double gyro_white = noise.gyro_noise_density * std::sqrt(rate_hz);
  const double acc_white = noise.accel_noise_density * std::sqrt(rate_hz);
  const double gyro_walk = noise.gyro_bias_random_walk * std::sqrt(dt);
  const double acc_walk = noise.accel_bias_random_walk * std::sqrt(dt);
  Eigen::Vector3d b_g = rng.normal3(noise.gyro_bias_initial_std);
  Eigen::Vector3d b_a = rng.normal3(noise.accel_bias_initial_std);

  out.reserve(static_cast<std::size_t>(std::ceil((t1 - t0) * rate_hz)) + 1);
  for (std::size_t k = 0;; ++k) {
    const double t = t0 + static_cast<double>(k) / rate_hz;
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
    m.gyro = omega_S + b_g + rng.normal3(gyro_white);
    m.acc = a_S + b_a + rng.normal3(acc_white);
    out.push_back(m);
    b_g += rng.normal3(gyro_walk);
    b_a += rng.normal3(acc_walk);
  }
  return out;
}

}  // namespace sylva::sim
