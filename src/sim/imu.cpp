#include "sylva/sim/imu.hpp"

#include <cmath>
#include <numbers>
#include <random>

namespace sylva::sim {
namespace {

// Own distributions: std:: distributions differ across standard libraries.
double uniform01(std::mt19937_64& rng) { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; }
double normal01(std::mt19937_64& rng) {  // Box-Muller; u1 in (0, 1) keeps log finite
  const double u1 = uniform01(rng), u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}
Eigen::Vector3d normal3(std::mt19937_64& rng, double std_dev) {
  const double x = normal01(rng), y = normal01(rng), z = normal01(rng);
  return std_dev * Eigen::Vector3d(x, y, z);
}

const Eigen::Vector3d kGravityN(0.0, 0.0, -kGravity);  // g^N

}  // namespace

std::vector<ImuSample> simulate_imu(const PlatformTrajectory& traj, const SE3& T_base_imu, double rate_hz,
                                    const ImuNoise& noise, std::uint64_t seed, double t0, double t1) {
  std::vector<ImuSample> out;
  if (!(rate_hz > 0.0) || !(t1 > t0)) return out;
  std::mt19937_64 rng(seed);
  const Eigen::Matrix3d R_BS = T_base_imu.rotation();
  const Eigen::Vector3d& t_BS = T_base_imu.translation();

  // Discrete noise of the continuous model at sample period dt = 1/rate:
  // white noise std = density * sqrt(rate), bias random walk step std = rw * sqrt(dt).
  const double dt = 1.0 / rate_hz;
  const double gyro_white = noise.gyro_noise_density * std::sqrt(rate_hz);
  const double acc_white = noise.accel_noise_density * std::sqrt(rate_hz);
  const double gyro_walk = noise.gyro_bias_random_walk * std::sqrt(dt);
  const double acc_walk = noise.accel_bias_random_walk * std::sqrt(dt);
  Eigen::Vector3d b_g = normal3(rng, noise.gyro_bias_initial_std);
  Eigen::Vector3d b_a = normal3(rng, noise.accel_bias_initial_std);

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
    m.gyro = omega_S + b_g + normal3(rng, gyro_white);
    m.acc = a_S + b_a + normal3(rng, acc_white);
    out.push_back(m);
    b_g += normal3(rng, gyro_walk);
    b_a += normal3(rng, acc_walk);
  }
  return out;
}

}  // namespace sylva::sim
