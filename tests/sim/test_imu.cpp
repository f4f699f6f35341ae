// IMU model (D4.4 eq. 1-5) and platform trajectories (issue 3).
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "sylva/sim/imu.hpp"
#include "sylva/sim/trajectory.hpp"

using namespace sylva;
using namespace sylva::sim;

namespace {

constexpr double kPi = std::numbers::pi;
const Eigen::Vector3d kG(0.0, 0.0, -kGravity);  // g^N

Eigen::Matrix3d rot(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// A lever arm and a rotated mounting (T_base_imu).
SE3 mounting() {
  return SE3(SO3::from_matrix(rot(0.3, -0.2, 0.8)), Eigen::Vector3d(0.2, -0.1, 0.3));
}

double rot_error(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return SO3::from_matrix(A.transpose() * B).log().norm();
}

// Substantial motion: ~3 m/s^2 turns, yaw rates of tens of degrees per second, roll/pitch swings.
PlatformTrajectory lively_trajectory() {
  std::vector<Eigen::Vector3d> pos, rpy;
  for (int j = 0; j < 26; ++j) {
    pos.emplace_back(6.0 * std::sin(0.35 * j) + 1.0 * j, 4.0 * std::cos(0.3 * j), 0.8 * std::sin(0.5 * j));
    rpy.emplace_back(0.25 * std::sin(0.45 * j), 0.2 * std::cos(0.55 * j), 0.35 * j + 0.6 * std::sin(0.3 * j));
  }
  return PlatformTrajectory::from_control_points(pos, rpy, 0.5);
}

// Independent strapdown integrator of the IMU point (trapezoid in velocity and position,
// midpoint rates in rotation), started from the true state; returns the final base pose.
SE3 integrate(const std::vector<ImuSample>& imu, const PlatformTrajectory& traj, const SE3& T_BS) {
  const Eigen::Matrix3d R_BS = T_BS.rotation();
  const Eigen::Vector3d t_BS = T_BS.translation();
  const MotionState s0 = traj.at(imu.front().t);
  Eigen::Matrix3d R = s0.pose.rotation();  // R_NB
  Eigen::Vector3d p = s0.pose.translation() + R * t_BS;
  Eigen::Vector3d v = s0.velocity + R * s0.omega.cross(t_BS);
  Eigen::Vector3d a = R * R_BS * imu.front().acc + kG;  // IMU point, world frame
  for (std::size_t k = 0; k + 1 < imu.size(); ++k) {
    const double dt = imu[k + 1].t - imu[k].t;
    const Eigen::Vector3d w = R_BS * (0.5 * (imu[k].gyro + imu[k + 1].gyro));  // eq. 4
    R = R * SO3::exp(w * dt).matrix();                                         // eq. 6, 9
    R = SO3::from_matrix(R).matrix();
    const Eigen::Vector3d a1 = R * R_BS * imu[k + 1].acc + kG;  // eq. 1: a_* = R a^S + g
    const Eigen::Vector3d v1 = v + 0.5 * (a + a1) * dt;
    p += 0.5 * (v + v1) * dt;
    v = v1;
    a = a1;
  }
  return SE3(SO3::from_matrix(R), p - R * t_BS);
}

// A sloped plane z = 0.08 x + 0.04 y (about 5 deg) on a 200 m tile.
World sloped_world() {
  World w;
  Heightfield& hf = w.terrain;
  hf.origin = Eigen::Vector2d(-100.0, -100.0);
  hf.cell = 0.5;
  hf.nx = hf.ny = 401;
  hf.z.resize(std::size_t(hf.nx) * hf.ny);
  for (int iy = 0; iy < hf.ny; ++iy)
    for (int ix = 0; ix < hf.nx; ++ix) {
      const double x = hf.origin.x() + ix * hf.cell, y = hf.origin.y() + iy * hf.cell;
      hf.z[std::size_t(iy) * hf.nx + ix] = float(0.08 * x + 0.04 * y);
    }
  // Straight 20 m east, a left 90 deg arc of radius 25 m, then 60 m north; 1 m spacing.
  std::vector<Eigen::Vector2d> trail;
  for (int i = 0; i < 20; ++i) trail.emplace_back(-60.0 + i, -20.0);
  for (int i = 0; i < 39; ++i) {
    const double a = -kPi / 2 + (kPi / 2) * i / 39.0;
    trail.emplace_back(-40.0 + 25.0 * std::cos(a), 5.0 + 25.0 * std::sin(a));
  }
  for (int i = 0; i <= 60; ++i) trail.emplace_back(-15.0, 5.0 + i);
  w.trails.push_back(trail);
  return w;
}

TrajectoryConfig config_for(Platform p) {
  TrajectoryConfig c;
  c.standstill_s = 2.0;
  switch (p) {
    case Platform::Backpack:
      c.speed_mps = 1.2, c.base_height_m = 1.5;
      c.bob_amplitude_m = 0.03, c.bob_frequency_hz = 1.8;
      c.yaw_sway_amplitude_rad = 0.04, c.yaw_sway_frequency_hz = 0.9;
      c.max_yaw_rate = 1.5;
      break;
    case Platform::Ugv: c.speed_mps = 1.5, c.base_height_m = 0.4; break;
    case Platform::Harvester: c.speed_mps = 0.6, c.base_height_m = 2.0; break;
  }
  return c;
}

double yaw_of(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

}  // namespace

TEST(Trajectory, AnalyticDerivativesMatchFiniteDifferences) {
  const PlatformTrajectory traj = lively_trajectory();
  const double h = 1e-5;
  for (double t = 0.31; t < 10.0; t += 0.37) {  // off the knots (jerk jumps there)
    const MotionState s = traj.at(t), m = traj.at(t - h), p = traj.at(t + h);
    EXPECT_LT((s.velocity - (p.pose.translation() - m.pose.translation()) / (2 * h)).norm(), 1e-6) << t;
    EXPECT_LT((s.acceleration - (p.velocity - m.velocity) / (2 * h)).norm(), 1e-6) << t;
    const Eigen::Vector3d w = (m.pose.so3().inverse() * p.pose.so3()).log() / (2 * h);
    EXPECT_LT((s.omega - w).norm(), 1e-6) << t;
    EXPECT_LT((s.alpha - (p.omega - m.omega) / (2 * h)).norm(), 1e-6) << t;
  }
  // C2 across a knot: acceleration and alpha continuous.
  const MotionState a = traj.at(3.0 - 1e-9), b = traj.at(3.0 + 1e-9);
  EXPECT_LT((a.acceleration - b.acceleration).norm(), 1e-6);
  EXPECT_LT((a.alpha - b.alpha).norm(), 1e-6);
  EXPECT_DOUBLE_EQ(traj.duration(), 23 * 0.5);
  EXPECT_EQ(traj.at(-1.0).pose.translation(), traj.at(0.0).pose.translation());  // clamped
  EXPECT_EQ(traj.at(99.0).pose.translation(), traj.at(traj.duration()).pose.translation());
}

TEST(Imu, AtRestReadsGravityOnly) {
  const World world = sloped_world();
  const PlatformTrajectory traj = PlatformTrajectory::plan(world, Platform::Ugv, config_for(Platform::Ugv), 20.0, 3);
  const SE3 T_BS = mounting();
  const auto imu = simulate_imu(traj, T_BS, 400.0, ImuNoise::none(), 1, 0.0, 2.0);
  ASSERT_EQ(imu.size(), 800u);
  for (const ImuSample& m : imu) {
    const MotionState s = traj.at(m.t);
    const Eigen::Matrix3d R_NS = s.pose.rotation() * T_BS.rotation();
    EXPECT_LT((m.acc - R_NS.transpose() * Eigen::Vector3d(0, 0, kGravity)).norm(), 1e-9);
    EXPECT_EQ(m.gyro, Eigen::Vector3d::Zero());
    EXPECT_EQ(s.velocity, Eigen::Vector3d::Zero());
  }
  // The base stands on the slope, so the IMU is tilted: gravity is not along its z axis.
  EXPECT_GT(std::abs(imu.front().acc.x()) + std::abs(imu.front().acc.y()), 0.5);
}

TEST(Imu, IntegratedMeasurementsReproduceTrajectory) {
  const PlatformTrajectory traj = lively_trajectory();
  const SE3 T_BS = mounting();
  double max_acc = 0.0, max_rate = 0.0;
  for (double t = 0.0; t <= 10.0; t += 0.01) {
    max_acc = std::max(max_acc, traj.at(t).acceleration.norm());
    max_rate = std::max(max_rate, traj.at(t).omega.norm());
  }
  EXPECT_GT(max_acc, 2.0);   // m/s^2
  EXPECT_GT(max_rate, 0.7);  // rad/s (40 deg/s)

  const MotionState truth = traj.at(10.0);
  double pos_err[2], rot_err[2];
  const double rates[2] = {400.0, 800.0};
  for (int r = 0; r < 2; ++r) {
    const auto imu = simulate_imu(traj, T_BS, rates[r], ImuNoise::none(), 0, 0.0, 10.0 + 0.5 / rates[r]);
    ASSERT_DOUBLE_EQ(imu.back().t, 10.0);
    const SE3 est = integrate(imu, traj, T_BS);
    pos_err[r] = (est.translation() - truth.pose.translation()).norm();
    rot_err[r] = rot_error(est.rotation(), truth.pose.rotation());
    RecordProperty(r == 0 ? "pos_err_400Hz" : "pos_err_800Hz", std::to_string(pos_err[r]));
    std::printf("[ imu ] %.0f Hz: position error %.3g m, orientation error %.3g rad after 10 s\n", rates[r],
                pos_err[r], rot_err[r]);
  }
  EXPECT_LT(pos_err[0], 0.01);
  EXPECT_LT(rot_err[0], 1e-3);
  // Second-order integrator: doubling the rate shrinks the error (~4x), so the check has teeth.
  EXPECT_LT(pos_err[1], 0.5 * pos_err[0]);
  EXPECT_LT(rot_err[1], 0.5 * rot_err[0]);
}

TEST(Imu, LeverArmCentripetalClosedForm) {
  // At a fixed position, constant yaw rate w about z: a linear yaw spline.
  const double w = 1.2, dt = 0.5;
  std::vector<Eigen::Vector3d> pos(8, Eigen::Vector3d(1.0, 2.0, 0.5)), rpy;
  for (int j = 0; j < 8; ++j) rpy.emplace_back(0.0, 0.0, w * dt * j);
  const PlatformTrajectory traj = PlatformTrajectory::from_control_points(pos, rpy, dt);
  const Eigen::Vector3d r(0.4, -0.3, 0.0);  // |r| = 0.5 m
  const Eigen::Matrix3d R_BS = rot(0.1, 0.2, 0.5);
  const SE3 T_BS(SO3::from_matrix(R_BS), r);
  const auto imu = simulate_imu(traj, T_BS, 100.0, ImuNoise::none(), 0, 0.5, 2.0);
  ASSERT_EQ(imu.size(), 150u);
  for (const ImuSample& m : imu) {
    // Centripetal w^2 |r| towards the axis, plus gravity (specific force +g up), in the IMU frame.
    const Eigen::Vector3d expected_B = -w * w * r + Eigen::Vector3d(0, 0, kGravity);
    EXPECT_LT((m.acc - R_BS.transpose() * expected_B).norm(), 1e-9);
    EXPECT_LT((m.gyro - R_BS.transpose() * Eigen::Vector3d(0, 0, w)).norm(), 1e-12);
    EXPECT_NEAR((R_BS * m.acc).head<2>().norm(), w * w * 0.5, 1e-9);
  }
}

TEST(Imu, WhiteNoiseMatchesDensity) {
  const std::vector<Eigen::Vector3d> still(4, Eigen::Vector3d(0, 0, 1)), level(4, Eigen::Vector3d::Zero());
  const PlatformTrajectory traj = PlatformTrajectory::from_control_points(still, level, 200.0);
  ImuNoise noise;
  noise.gyro_bias_random_walk = noise.accel_bias_random_walk = 0.0;
  noise.gyro_bias_initial_std = noise.accel_bias_initial_std = 0.0;
  const double rate = 200.0;
  const auto imu = simulate_imu(traj, SE3(), rate, noise, 7, 0.0, 100.0);
  ASSERT_EQ(imu.size(), 20000u);
  Eigen::Array3d sg = Eigen::Array3d::Zero(), sg2 = sg, sa = sg, sa2 = sg;
  for (const ImuSample& m : imu) {
    const Eigen::Array3d g = m.gyro.array(), a = (m.acc - Eigen::Vector3d(0, 0, kGravity)).array();
    sg += g, sg2 += g * g, sa += a, sa2 += a * a;
  }
  const double N = double(imu.size());
  const Eigen::Array3d std_g = (sg2 / N - (sg / N).square()).sqrt(), std_a = (sa2 / N - (sa / N).square()).sqrt();
  const double eg = noise.gyro_noise_density * std::sqrt(rate), ea = noise.accel_noise_density * std::sqrt(rate);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(std_g[i] / eg, 1.0, 0.05);
    EXPECT_NEAR(std_a[i] / ea, 1.0, 0.05);
    EXPECT_LT(std::abs(sg[i] / N), 4.0 * eg / std::sqrt(N));
  }
}

TEST(Imu, BiasRandomWalkGrowsWithSqrtTime) {
  const std::vector<Eigen::Vector3d> still(4, Eigen::Vector3d::Zero());
  const PlatformTrajectory traj = PlatformTrajectory::from_control_points(still, still, 100.0);
  ImuNoise noise = ImuNoise::none();
  noise.gyro_bias_random_walk = 2.0e-5;
  noise.accel_bias_random_walk = 3.0e-4;
  const double rate = 100.0;
  // Variance over 200 runs x 3 axes of the bias at 10 s and 40 s.
  double vg10 = 0, vg40 = 0, va10 = 0, va40 = 0;
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const auto imu = simulate_imu(traj, SE3(), rate, noise, seed, 0.0, 40.0 + 0.5 / rate);
    const ImuSample &m10 = imu[1000], &m40 = imu[4000];
    vg10 += m10.gyro.squaredNorm(), vg40 += m40.gyro.squaredNorm();
    va10 += (m10.acc - Eigen::Vector3d(0, 0, kGravity)).squaredNorm();
    va40 += (m40.acc - Eigen::Vector3d(0, 0, kGravity)).squaredNorm();
    n += 3;
  }
  const double sg10 = std::sqrt(vg10 / n), sg40 = std::sqrt(vg40 / n);
  const double sa10 = std::sqrt(va10 / n), sa40 = std::sqrt(va40 / n);
  EXPECT_NEAR(sg10 / (noise.gyro_bias_random_walk * std::sqrt(10.0)), 1.0, 0.12);
  EXPECT_NEAR(sa40 / (noise.accel_bias_random_walk * std::sqrt(40.0)), 1.0, 0.12);
  EXPECT_NEAR(sg40 / sg10, 2.0, 0.3);  // sqrt(40 / 10)
  EXPECT_NEAR(sa40 / sa10, 2.0, 0.3);
}

TEST(Imu, InitialBiasAndDeterminism) {
  const std::vector<Eigen::Vector3d> still(4, Eigen::Vector3d::Zero());
  const PlatformTrajectory traj = PlatformTrajectory::from_control_points(still, still, 10.0);
  ImuNoise noise = ImuNoise::none();
  noise.gyro_bias_initial_std = 1e-3;
  double v = 0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) v += simulate_imu(traj, SE3(), 100.0, noise, seed, 0.0, 0.01)[0].gyro.squaredNorm();
  EXPECT_NEAR(std::sqrt(v / 900.0) / 1e-3, 1.0, 0.1);

  const PlatformTrajectory lively = lively_trajectory();
  const auto a = simulate_imu(lively, mounting(), 200.0, ImuNoise{}, 5, 1.0, 3.0);
  const auto b = simulate_imu(lively, mounting(), 200.0, ImuNoise{}, 5, 1.0, 3.0);
  const auto c = simulate_imu(lively, mounting(), 200.0, ImuNoise{}, 6, 1.0, 3.0);
  ASSERT_EQ(a.size(), 400u);
  ASSERT_DOUBLE_EQ(a.front().t, 1.0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].acc, b[i].acc);
    EXPECT_EQ(a[i].gyro, b[i].gyro);
  }
  EXPECT_NE(a[10].gyro, c[10].gyro);
}

class PlanTest : public ::testing::TestWithParam<Platform> {};

TEST_P(PlanTest, FollowsTrailSmoothlyFromRest) {
  const Platform platform = GetParam();
  const World world = sloped_world();
  const TrajectoryConfig cfg = config_for(platform);
  const double duration = 60.0;
  const PlatformTrajectory traj = PlatformTrajectory::plan(world, platform, cfg, duration, 11);
  ASSERT_DOUBLE_EQ(traj.duration(), duration);
  const bool backpack = platform == Platform::Backpack;

  const MotionState s0 = traj.at(0.0);
  EXPECT_LT((s0.pose.translation().head<2>() - world.trails[0][0]).norm(), 1e-9);
  const double deg = kPi / 180.0;
  const double dt = 1e-3;
  double max_speed = 0, max_jump = 0, max_dyaw = 0, max_da = 0, max_z_err = 0, max_tilt_err = 0, max_trail = 0,
         max_rate = 0, max_rp = 0;
  MotionState prev = s0;
  for (int k = 1; k <= int(duration / dt); ++k) {
    const double t = k * dt;
    const MotionState s = traj.at(t);
    const Eigen::Vector3d p = s.pose.translation();
    const Eigen::Matrix3d R = s.pose.rotation();
    if (t < cfg.standstill_s) {  // exact rest
      ASSERT_EQ(p, s0.pose.translation()) << t;
      ASSERT_EQ(R, s0.pose.rotation()) << t;
      ASSERT_EQ(s.velocity, Eigen::Vector3d::Zero()) << t;
      ASSERT_EQ(s.acceleration, Eigen::Vector3d::Zero()) << t;
      ASSERT_EQ(s.omega, Eigen::Vector3d::Zero()) << t;
      ASSERT_EQ(s.alpha, Eigen::Vector3d::Zero()) << t;
    }
    max_speed = std::max(max_speed, s.velocity.norm());
    max_jump = std::max(max_jump, (p - prev.pose.translation()).norm());
    max_dyaw = std::max(max_dyaw, std::abs(std::remainder(yaw_of(R) - yaw_of(prev.pose.rotation()), 2 * kPi)));
    max_da = std::max(max_da, (s.acceleration - prev.acceleration).norm());
    max_rate = std::max(max_rate, std::abs(s.omega.z()));
    max_trail = std::max(max_trail, world.trail_distance(p.x(), p.y()));
    const double ground = world.terrain.height(p.x(), p.y()) + cfg.base_height_m;
    max_z_err = std::max(max_z_err, std::abs(p.z() - ground));
    if (!backpack) {
      const Eigen::Vector3d n = world.terrain.normal(p.x(), p.y());
      max_tilt_err = std::max(max_tilt_err, std::acos(std::min(1.0, R.col(2).dot(n))));
    } else {
      max_rp = std::max(max_rp, std::acos(std::min(1.0, R(2, 2))));  // tilt from vertical
    }
    prev = s;
  }
  const double v = cfg.speed_mps;
  EXPECT_LE(max_speed, 1.3 * v);
  EXPECT_GT(max_speed, 0.8 * v);
  EXPECT_LE(max_jump, 1.3 * v * dt);
  EXPECT_LT(max_dyaw, 5e-3);                      // yaw continuous
  EXPECT_LT(max_da, backpack ? 0.1 : 0.01);       // acceleration continuous (m/s^2 per ms)
  EXPECT_LT(max_trail, 1.0);                      // on the 3 m trail
  if (backpack) {
    EXPECT_LT(max_z_err, cfg.bob_amplitude_m + 0.02);
    EXPECT_LT(max_rp, 3.0 * deg);  // small sway
    EXPECT_LT(max_rate, 1.1 * cfg.max_yaw_rate);
    EXPECT_GT(max_rate, 0.4 * cfg.max_yaw_rate);  // look-arounds happen
  } else {
    EXPECT_LT(max_z_err, 0.02);       // wheels on the ground
    EXPECT_LT(max_tilt_err, 1 * deg);  // base z along the terrain normal
  }
  EXPECT_GT((traj.at(duration).pose.translation() - s0.pose.translation()).norm(), 0.5 * v * (duration - 4.0));
  std::printf("[ plan ] max speed %.3f m/s, max yaw rate %.3f rad/s, z err %.4f m, trail dist %.3f m\n", max_speed,
              max_rate, max_z_err, max_trail);

  // Deterministic for a seed; another seed gives another trajectory.
  const PlatformTrajectory again = PlatformTrajectory::plan(world, platform, cfg, duration, 11);
  const PlatformTrajectory other = PlatformTrajectory::plan(world, platform, cfg, duration, 12);
  bool differs = false;
  for (double t = 0.0; t <= duration; t += 0.25) {
    EXPECT_EQ(traj.at(t).pose.translation(), again.at(t).pose.translation());
    EXPECT_EQ(traj.at(t).pose.rotation(), again.at(t).pose.rotation());
    differs |= (traj.at(t).pose.translation() - other.at(t).pose.translation()).norm() > 1e-3;
  }
  EXPECT_TRUE(differs);
}

INSTANTIATE_TEST_SUITE_P(Platforms, PlanTest,
                         ::testing::Values(Platform::Backpack, Platform::Ugv, Platform::Harvester),
                         [](const auto& info) {
                           return info.param == Platform::Backpack ? "Backpack"
                                  : info.param == Platform::Ugv    ? "Ugv"
                                                                   : "Harvester";
                         });

TEST(Plan, StopsAtEndOfShortTrail) {
  World world = sloped_world();
  world.trails[0].clear();
  for (int i = 0; i <= 15; ++i) world.trails[0].emplace_back(-10.0 + i, 3.0);  // 15 m
  const TrajectoryConfig cfg = config_for(Platform::Ugv);
  const PlatformTrajectory traj = PlatformTrajectory::plan(world, Platform::Ugv, cfg, 40.0, 2);
  double max_speed = 0, max_x = -1e9;
  Eigen::Vector3d prev = traj.at(0.0).pose.translation();
  for (double t = 0.0; t <= 40.0; t += 1e-3) {
    const MotionState s = traj.at(t);
    const Eigen::Vector3d p = s.pose.translation();
    max_speed = std::max(max_speed, s.velocity.norm());
    max_x = std::max(max_x, p.x());
    EXPECT_LE((p - prev).norm(), 1.3 * cfg.speed_mps * 1e-3 + 1e-12);
    prev = p;
  }
  const MotionState end = traj.at(40.0);
  EXPECT_LE(max_speed, 1.3 * cfg.speed_mps);
  EXPECT_LE(max_x, 5.0);  // never past the trail end
  EXPECT_LT((end.pose.translation().head<2>() - Eigen::Vector2d(5.0, 3.0)).norm(), 1.0);
  EXPECT_LT(end.velocity.norm(), 1e-9);  // at rest at the end
  EXPECT_LT(end.omega.norm(), 1e-9);
}

TEST(Plan, LoopDrivesTheTrailThereAndBack) {
  World world = sloped_world();
  world.trails[0].clear();
  for (int i = 0; i <= 15; ++i) world.trails[0].emplace_back(-10.0 + i, 3.0);  // 15 m along +x
  TrajectoryConfig cfg = config_for(Platform::Ugv);
  cfg.loop = true;
  const double duration = 80.0;
  const PlatformTrajectory traj = PlatformTrajectory::plan(world, Platform::Ugv, cfg, duration, 2);
  double max_speed = 0, max_x = -1e9, min_x = 1e9, max_yaw = 0, prev_vx = 0;
  std::vector<std::pair<double, double>> turns;  // (x, speed) where the motion along x reverses
  Eigen::Vector3d prev = traj.at(0.0).pose.translation();
  for (double t = 0.0; t <= duration; t += 1e-3) {
    const MotionState s = traj.at(t);
    const Eigen::Vector3d p = s.pose.translation();
    max_speed = std::max(max_speed, s.velocity.norm());
    max_x = std::max(max_x, p.x()), min_x = std::min(min_x, p.x());
    max_yaw = std::max(max_yaw, std::abs(s.pose.so3().log().z()));  // reverses without turning
    EXPECT_LE((p - prev).norm(), 1.3 * cfg.speed_mps * 1e-3 + 1e-12);
    if (std::abs(s.velocity.x()) > 1e-3) {
      if (prev_vx != 0 && (prev_vx > 0) != (s.velocity.x() > 0)) turns.emplace_back(p.x(), s.velocity.norm());
      prev_vx = s.velocity.x();
    }
    prev = p;
  }
  EXPECT_LE(max_speed, 1.3 * cfg.speed_mps);
  EXPECT_LE(max_x, 5.0);
  EXPECT_GE(min_x, -10.5);
  EXPECT_LT(max_yaw, 0.2);
  // Legs of ~14.5 m / 1.5 m/s + 2 s of ramps after 2 s standing: 6 reversals in 80 s, alternately at
  // the far end and back at the start, slow there.
  ASSERT_GE(turns.size(), 5u);
  for (std::size_t i = 0; i < turns.size(); ++i) {
    EXPECT_NEAR(turns[i].first, i % 2 == 0 ? 4.5 : -10.0, 0.6) << "turn " << i;
    EXPECT_LT(turns[i].second, 0.2) << "turn " << i;
  }
}
