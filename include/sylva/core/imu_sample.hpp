#pragma once
// One IMU measurement, in the IMU's own frame (what io reads and odometry consumes).
#include <Eigen/Core>

namespace sylva {

struct ImuSample {
  double t = 0.0;                                  // seconds
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();   // specific force, m/s^2 (+9.81 z at rest, level)
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();  // angular rate, rad/s
};

}  // namespace sylva
