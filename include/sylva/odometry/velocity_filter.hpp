#pragma once
// Base velocity from the IMU and the ICP positions: a constant-acceleration Kalman filter on
// [p, v] in the navigation frame, driven by the scan's averaged kinematic acceleration (D4.4 eq. 1,
// §2.2.1) and corrected by each registered position. Why: the finite difference of two ICP
// positions a scan apart carries their centimetre jitter into the velocity (0.1-0.2 m/s), and the
// velocity drives both the prediction and the deskew (eq. 7-10) of the next scan.
#include <Eigen/Core>

namespace sylva::odometry {

struct VelocityFilter {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  // The axes share one 2x2 covariance of (p, v): the noises below are isotropic.
  Eigen::Matrix2d P = Eigen::Matrix2d::Zero();

  void reset(const Eigen::Vector3d& position, double velocity_sigma);
  // dt seconds at constant acceleration a_N; accel_noise in m/s^2/sqrt(Hz) (random acceleration).
  void predict(const Eigen::Vector3d& a_N, double dt, double accel_noise);
  // A measured position with standard deviation position_noise (m).
  void update(const Eigen::Vector3d& position, double position_noise);
};

}  // namespace sylva::odometry
