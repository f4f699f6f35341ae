#include "sylva/odometry/velocity_filter.hpp"

#include <Eigen/LU>

namespace sylva::odometry {

void VelocityFilter::reset(const Eigen::Vector3d& position, double velocity_sigma) {
  p = position;
  v.setZero();
  P << 0.0, 0.0, 0.0, velocity_sigma * velocity_sigma;
}

void VelocityFilter::predict(const Eigen::Vector3d& a_N, double dt, double accel_noise) {
  p += v * dt + 0.5 * a_N * dt * dt;
  v += a_N * dt;
  Eigen::Matrix2d F;
  F << 1.0, dt, 0.0, 1.0;
  Eigen::Matrix2d Q;  // white-noise acceleration, integrated over dt
  Q << dt * dt * dt / 3.0, dt * dt / 2.0, dt * dt / 2.0, dt;
  P = F * P * F.transpose() + accel_noise * accel_noise * Q;
}

void VelocityFilter::update(const Eigen::Vector3d& position, double position_noise) {
  const double s = P(0, 0) + position_noise * position_noise;
  const Eigen::Vector2d K = P.col(0) / s;
  const Eigen::Vector3d innovation = position - p;
  p += K(0) * innovation;
  v += K(1) * innovation;
  P -= K * P.row(0);
}

}  // namespace sylva::odometry
