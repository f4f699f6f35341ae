#include "sylva/navigation/platform.hpp"

#include <algorithm>
#include <cmath>

namespace sylva::navigation {
namespace {

double approach(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}

}  // namespace

PlatformState step(const PlatformState& s, const VelocityCommand& c, const PlatformLimits& l, double dt) {
  PlatformState n = s;
  const double v_target = std::clamp(c.v, -l.max_reverse, l.max_speed);
  const double w_target = std::clamp(c.omega, -l.max_yaw_rate, l.max_yaw_rate);
  n.v = approach(s.v, v_target, l.max_accel * dt);
  n.omega = approach(s.omega, w_target, l.max_yaw_accel * dt);
  // Exact unicycle arc: heading changes by omega dt, the chord is v dt sinc(omega dt / 2).
  const double dyaw = n.omega * dt, mid = s.yaw + 0.5 * dyaw;
  const double chord = std::abs(dyaw) < 1e-9 ? n.v * dt : n.v * dt * std::sin(0.5 * dyaw) / (0.5 * dyaw);
  n.x = s.x + chord * std::cos(mid);
  n.y = s.y + chord * std::sin(mid);
  n.yaw = s.yaw + dyaw;
  return n;
}

}  // namespace sylva::navigation
