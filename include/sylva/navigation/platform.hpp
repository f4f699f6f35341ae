#pragma once
// The kinematic platform of `sylva navigate` (issue 23): a unicycle / skid-steer base driven by
// (v, omega) commands, with speed, acceleration and yaw-rate limits. Plane only (x, y, yaw): the
// simulator puts it on the terrain (sim/trajectory.hpp terrain_roll_pitch) for the sensors.
#include <Eigen/Core>

namespace sylva::navigation {

struct PlatformLimits {
  double max_speed = 1.2;       // m/s forward
  double max_reverse = 0.5;     // m/s backward
  double max_accel = 0.8;       // m/s^2 (speeding up and braking)
  double max_yaw_rate = 0.8;    // rad/s
  double max_yaw_accel = 2.0;   // rad/s^2
  template <class V>
  void visit(V& v) {
    v("max_speed", max_speed); v("max_reverse", max_reverse); v("max_accel", max_accel);
    v("max_yaw_rate", max_yaw_rate); v("max_yaw_accel", max_yaw_accel);
  }
};

struct PlatformState {
  double x = 0.0, y = 0.0, yaw = 0.0;  // yaw unwrapped (continuous), rad
  double v = 0.0, omega = 0.0;         // m/s along the heading, rad/s
  Eigen::Vector2d xy() const { return {x, y}; }
};

struct VelocityCommand {
  double v = 0.0, omega = 0.0;
};

// One step of dt: the command clamped to the limits, reached at most at the acceleration limits,
// then the unicycle integrated exactly (arc of constant v, omega over dt at the new rates).
PlatformState step(const PlatformState& s, const VelocityCommand& command, const PlatformLimits& limits, double dt);

}  // namespace sylva::navigation
