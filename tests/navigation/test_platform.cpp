// The kinematic platform (issue 23): commanded velocity -> pose on flat ground against the closed-form
// unicycle, and every limit respected.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "sylva/navigation/platform.hpp"

using namespace sylva::navigation;

TEST(Platform, StraightLineReachesCruiseAtTheAccelerationLimit) {
  PlatformLimits l;
  PlatformState s;
  const double dt = 0.01;
  for (int k = 0; k < 300; ++k) s = step(s, {1.0, 0.0}, l, dt);  // 3 s
  // Ramp to 1 m/s at 0.8 m/s^2 (1.25 s, 0.625 m), then 1.75 s at 1 m/s: 2.375 m (discrete ramp: +dt/2 v).
  EXPECT_NEAR(s.v, 1.0, 1e-12);
  EXPECT_NEAR(s.x, 0.625 + 1.75, 0.02);
  EXPECT_NEAR(s.y, 0.0, 1e-12);
}

TEST(Platform, ConstantTurnFollowsTheCircle) {
  PlatformLimits l;
  PlatformState s;
  s.v = 0.5, s.omega = 0.25;  // at the commanded rates already: exact arc of radius 2 m
  const double dt = 0.1;
  for (int k = 0; k < 40; ++k) s = step(s, {0.5, 0.25}, l, dt);
  const double th = 0.25 * 4.0;
  EXPECT_NEAR(s.yaw, th, 1e-12);
  EXPECT_NEAR(s.x, 2.0 * std::sin(th), 1e-9);
  EXPECT_NEAR(s.y, 2.0 * (1.0 - std::cos(th)), 1e-9);
}

TEST(Platform, LimitsAreRespected) {
  PlatformLimits l;
  PlatformState s, prev;
  const double dt = 0.05;
  const VelocityCommand wild[] = {{5.0, 3.0}, {-4.0, -3.0}, {0.0, 2.0}, {3.0, -5.0}};
  for (int k = 0; k < 400; ++k) {
    prev = s;
    s = step(s, wild[(k / 37) % 4], l, dt);
    EXPECT_LE(s.v, l.max_speed + 1e-12);
    EXPECT_GE(s.v, -l.max_reverse - 1e-12);
    EXPECT_LE(std::abs(s.omega), l.max_yaw_rate + 1e-12);
    EXPECT_LE(std::abs(s.v - prev.v), l.max_accel * dt + 1e-12);
    EXPECT_LE(std::abs(s.omega - prev.omega), l.max_yaw_accel * dt + 1e-12);
    EXPECT_LE(std::hypot(s.x - prev.x, s.y - prev.y), std::abs(s.v) * dt + 1e-12);
  }
  EXPECT_NEAR(s.v, std::clamp(wild[(399 / 37) % 4].v, -l.max_reverse, l.max_speed), 1e-9);  // held long enough to reach it
}
