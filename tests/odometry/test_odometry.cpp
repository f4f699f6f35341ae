// Odometry (D4.4 §2): deskew, voxel map, ICP, gravity term, initialisation, end to end.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "sylva/core/config.hpp"
#include "sylva/odometry/config.hpp"
#include "sylva/odometry/deskew.hpp"
#include "sylva/odometry/odometry.hpp"
#include "sylva/odometry/preprocessing.hpp"
#include "sylva/odometry/registration.hpp"
#include "sylva/odometry/velocity_filter.hpp"
#include "sylva/odometry/voxel_hash_map.hpp"
#include "sylva/sim/imu.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/scene.hpp"
#include "sylva/sim/sequence.hpp"
#include "sylva/sim/trajectory.hpp"
#include "sylva/sim/world.hpp"
#include "simulated_run.hpp"

using namespace sylva;
using namespace sylva::odometry;
using Eigen::Vector3d;

namespace {

constexpr double kDeg = M_PI / 180.0;

SO3 rpy(double r, double p, double y) {
  return SO3(Eigen::Quaterniond(Eigen::AngleAxisd(y, Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Vector3d::UnitY()) *
                                Eigen::AngleAxisd(r, Vector3d::UnitX())));
}

double roll_of(const SO3& R) {
  const Eigen::Matrix3d M = R.matrix();
  return std::atan2(M(2, 1), M(2, 2));
}

// Random points on the walls x = +-x0, y in [-hy, hy], z in [-hz, hz].
std::vector<Vector3d> two_walls(std::mt19937& rng, double x0, double hy, double hz, int n) {
  std::uniform_real_distribution<double> uy(-hy, hy), uz(-hz, hz);
  std::vector<Vector3d> out;
  for (int i = 0; i < n; ++i) out.emplace_back(i % 2 ? x0 : -x0, uy(rng), uz(rng));
  return out;
}

// A structured scene: ground, a wall, a few trunks (cylinders), a box.
std::vector<Vector3d> structured_scene(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vector3d> out;
  for (int i = 0; i < 30000; ++i) out.emplace_back(-15 + 30 * u(rng), -15 + 30 * u(rng), 0.0);
  for (int i = 0; i < 8000; ++i) out.emplace_back(12.0, -10 + 20 * u(rng), 4 * u(rng));
  const Vector3d trunks[] = {{3, 2, 0.3}, {-4, 5, 0.25}, {6, -6, 0.4}, {-7, -3, 0.2}, {1, -9, 0.35}, {-2, 9, 0.3}};
  for (const auto& c : trunks)
    for (int i = 0; i < 3000; ++i) {
      const double a = 2 * M_PI * u(rng);
      out.emplace_back(c.x() + c.z() * std::cos(a), c.y() + c.z() * std::sin(a), 8 * u(rng));
    }
  for (int i = 0; i < 4000; ++i) out.emplace_back(-10 + 2 * u(rng), -10.0, 2 * u(rng));  // box side
  for (int i = 0; i < 4000; ++i) out.emplace_back(-10.0, -10 + 2 * u(rng), 2 * u(rng));
  return out;
}

}  // namespace

TEST(OdometryConfig, DefaultsAndYamlRoundTrip) {
  OdometryConfig c;
  EXPECT_EQ(c.max_points_per_voxel, 20);
  EXPECT_DOUBLE_EQ(c.initial_threshold, 2.0);
  c.voxel_size = 0.75;
  c.use_imu = false;
  OdometryConfig r;
  apply_config(parse_yaml(to_yaml(c), "test"), r, "test");
  EXPECT_DOUBLE_EQ(r.voxel_size, 0.75);
  EXPECT_FALSE(r.use_imu);
}

TEST(Preprocessing, RangeFilterAndDeterministicVoxelDownsample) {
  const std::vector<Vector3d> p = {{0.1, 0, 0}, {1, 0, 0}, {1.1, 0, 0}, {5, 5, 0}, {200, 0, 0}};
  const auto f = range_filter(p, 0.5, 100.0);
  ASSERT_EQ(f.size(), 3u);
  const auto d = voxel_downsample(f, 1.0);  // first point per voxel
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0], Vector3d(1, 0, 0));
  std::mt19937 rng(3);
  const auto scene = structured_scene(rng);
  const auto [merge, kp] = double_downsample(scene, 0.5);
  EXPECT_LT(kp.size(), merge.size());
  EXPECT_LT(merge.size(), scene.size());
  EXPECT_EQ(double_downsample(scene, 0.5).second, kp);
}

TEST(VoxelHashMap, BoundedVoxelsNearestNeighbourAndPruning) {
  VoxelHashMap map(1.0, 10.0, 5);
  std::vector<Vector3d> pts;
  for (int i = 0; i < 100; ++i) pts.emplace_back(0.5 + 0.004 * i, 0.5, 0.5);  // all in voxel (0,0,0)
  pts.emplace_back(30, 0, 0);
  map.add_points(pts);
  EXPECT_LE(map.num_points(), 6u);
  const auto [nn, d] = map.closest_neighbor(Vector3d(1.2, 0.5, 0.5));  // neighbouring voxel
  EXPECT_LT(d, 0.9);
  EXPECT_NEAR(nn.y(), 0.5, 1e-12);
  EXPECT_TRUE(std::isinf(map.closest_neighbor(Vector3d(5, 5, 5)).second));
  map.remove_far(Vector3d::Zero());
  EXPECT_EQ(map.num_voxels(), 1u);
}

// D4.4 eq. 4-10: a scan taken while the base yaws at a known constant rate, IMU on a
// lever arm (centripetal term of eq. 5); the exact model puts every point where the
// static structure is seen from the end pose.
TEST(Deskew, RotatingScanImuModelIsExact) {
  const double w = 1.2, t0 = 10.0, period = 0.1;
  const SE3 T_base_imu(rpy(0.1, -0.2, 0.7), Vector3d(0.1, -0.05, 0.2));
  const SO3 R_tilt = rpy(0.05, -0.03, 0.0);  // a constant tilt: gravity in the base frame is not -z
  auto pose = [&](double t) { return SE3(R_tilt * SO3::exp(Vector3d(0, 0, w * (t - t0))), Vector3d(1, 2, 0.5)); };
  // Exact IMU readings (eq. 1, 2): omega constant, specific force of the lever arm point.
  std::vector<ImuSample> imu;
  const Eigen::Matrix3d R_SB = T_base_imu.rotation().transpose();
  const Vector3d wB(0, 0, w), r = T_base_imu.translation();
  for (double t = t0 - 0.05; t <= t0 + 0.15; t += 0.0025) {
    ImuSample s;
    s.t = t;
    s.gyro = R_SB * wB;
    const Vector3d a_imu_B = wB.cross(wB.cross(r));
    const Vector3d g_B = pose(t).so3().inverse() * Vector3d(0, 0, -9.81);
    s.acc = R_SB * (a_imu_B - g_B);
    imu.push_back(s);
  }
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-20, 20);
  std::vector<Vector3d> world, meas, expect;
  std::vector<double> times;
  for (int i = 0; i < 2000; ++i) {
    const Vector3d p(u(rng), u(rng), 0.2 * u(rng));
    const double ti = t0 + period * i / 1999.0;
    world.push_back(p);
    times.push_back(ti);
    meas.push_back(pose(ti).inverse() * p);
    expect.push_back(pose(t0 + period).inverse() * p);
  }
  const ImuAverage avg = average_imu(imu, t0, t0 + period, T_base_imu);
  ASSERT_TRUE(avg.valid);
  EXPECT_LT((avg.omega_B - wB).norm(), 1e-12);
  const ImuMotionModel model = make_motion_model(avg, Vector3d::Zero(), pose(t0).so3());
  EXPECT_LT(model.acc_kin_B.norm(), 1e-9);  // lever arm and gravity removed exactly
  const auto out = deskew_imu(meas, times, model, t0, t0 + period);
  double max_err = 0, max_skew = 0;
  for (std::size_t i = 0; i < out.size(); ++i)
    max_err = std::max(max_err, (out[i] - expect[i]).norm()), max_skew = std::max(max_skew, (meas[i] - expect[i]).norm());
  EXPECT_LT(max_err, 1e-6);
  EXPECT_GT(max_skew, 1.0);  // the raw scan is badly skewed

  // Constant-velocity deskew with the body twist, and §3 re-deskew by se(3) interpolation.
  Vector6d xi = Vector6d::Zero();
  xi.tail<3>() = wB;
  const auto cv = deskew_constant_velocity(meas, times, xi, t0 + period);
  PointCloud scan;
  scan.stamp = t0;
  for (std::size_t i = 0; i < meas.size(); ++i) scan.xyz.push_back(meas[i]), scan.time.push_back(float(times[i] - t0));
  const PointCloud re = redeskew(scan, pose(t0), t0, pose(t0 + period), t0 + period, 0.0, 1e9);
  ASSERT_EQ(re.size(), scan.size());
  double max_cv = 0, max_re = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    max_cv = std::max(max_cv, (cv[i] - expect[i]).norm());
    const double ti = t0 + double(scan.time[i]);  // float times: compare with the float time
    max_re = std::max(max_re, (re.xyz[i] - pose(t0 + period).inverse() * (pose(ti) * meas[i])).norm());
  }
  EXPECT_LT(max_cv, 1e-6);
  EXPECT_LT(max_re, 1e-6);
  EXPECT_LT(redeskew(scan, pose(t0), t0, pose(t0 + period), t0 + period, 5.0, 20.0).size(), scan.size());
}

// A gait-like sway: the yaw rate swings within one sweep, so one mean rate per scan (D4.4 §2.2.1)
// mis-deskews the middle of the scan while integrating every sample follows it.
TEST(Deskew, SampleIntegrationFollowsAVaryingRate) {
  const double t0 = 5.0, period = 0.1, A = 0.02, f = 9.0;  // 0.02 rad sway at 9 Hz
  const SE3 T_base_imu(rpy(0.0, 0.0, 0.3), Vector3d(0.05, 0.02, 0.25));
  const Vector3d v(1.2, 0.0, 0.0);
  auto yaw = [&](double t) { return A * std::sin(2 * M_PI * f * (t - t0)); };
  auto pose = [&](double t) { return SE3(SO3::exp(Vector3d(0, 0, yaw(t))), v * (t - t0)); };
  std::vector<ImuSample> imu;
  const Eigen::Matrix3d R_SB = T_base_imu.rotation().transpose();
  const Vector3d r = T_base_imu.translation();
  for (double t = t0; t <= t0 + period + 1e-9; t += 0.0025) {
    const double w = A * 2 * M_PI * f * std::cos(2 * M_PI * f * (t - t0));
    const double w_dot = -A * std::pow(2 * M_PI * f, 2) * std::sin(2 * M_PI * f * (t - t0));
    const Vector3d wB(0, 0, w), wdB(0, 0, w_dot);
    // Specific force at the IMU: lever-arm acceleration minus gravity, in the IMU frame.
    const Vector3d a_imu_B = wdB.cross(r) + wB.cross(wB.cross(r));
    const Vector3d g_B = pose(t).so3().inverse() * Vector3d(0, 0, -9.81);
    ImuSample s;
    s.t = t;
    s.gyro = R_SB * wB;
    s.acc = R_SB * (a_imu_B - g_B);
    imu.push_back(s);
  }
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-20, 20);
  std::vector<Vector3d> meas, expect;
  std::vector<double> times;
  for (int i = 0; i < 2000; ++i) {
    const Vector3d p(u(rng), u(rng), 0.2 * u(rng));
    const double ti = t0 + period * i / 1999.0;
    times.push_back(ti);
    meas.push_back(pose(ti).inverse() * p);
    expect.push_back(pose(t0 + period).inverse() * p);
  }
  const Vector3d v0_B = v;  // yaw(t0) = 0
  const ImuMotionModel avg_model =
      make_motion_model(average_imu(imu, t0, t0 + period, T_base_imu), v0_B, pose(t0).so3());
  const ImuMotionModel smp_model =
      make_motion_model_from_samples(imu, t0, t0 + period, T_base_imu, Vector3d::Zero(), v0_B, pose(t0).so3());
  ASSERT_FALSE(smp_model.knots.empty());
  auto max_error = [&](const ImuMotionModel& m) {
    const auto out = deskew_imu(meas, times, m, t0, t0 + period);
    double e = 0;
    for (std::size_t i = 0; i < out.size(); ++i) e = std::max(e, (out[i] - expect[i]).norm());
    return e;
  };
  const double e_avg = max_error(avg_model), e_smp = max_error(smp_model);
  std::printf("[ deskew   ] max error: mean rate %.4f m, every sample %.4f m\n", e_avg, e_smp);
  EXPECT_GT(e_avg, 0.2);    // tens of centimetres at 20-30 m
  EXPECT_LT(e_smp, 0.01);   // trapezoid at 400 Hz
  // The end of the interval: the integrated model lands on the true relative pose.
  const SE3 E = (pose(t0).inverse() * pose(t0 + period)).inverse() * smp_model.delta(period);
  EXPECT_LT(E.so3().log().norm(), 2e-3);
  EXPECT_LT(E.translation().norm(), 2e-3);
}

// Constant acceleration, positions with 1 cm noise: the filter's velocity is far closer to the
// truth than the finite difference of two positions (what the odometry used before).
TEST(VelocityFilter, SmoothsNoisyPositionsWithTheAcceleration) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 0.01);
  const Vector3d a(0.5, -0.2, 0.1), v0(1.0, 0.0, 0.0);
  const double dt = 0.1;
  VelocityFilter f;
  f.reset(Vector3d::Zero(), 0.01);
  f.v = v0;
  Vector3d prev_meas = Vector3d::Zero();
  double err_f = 0, err_d = 0;
  int count = 0;
  for (int k = 1; k <= 200; ++k) {
    const double t = k * dt;
    const Vector3d p = v0 * t + 0.5 * a * t * t, v = v0 + a * t;
    const Vector3d meas = p + Vector3d(n(rng), n(rng), n(rng));
    f.predict(a, dt, 0.05);
    f.update(meas, 0.01);
    if (k > 20) {
      err_f += (f.v - v).squaredNorm();
      err_d += ((meas - prev_meas) / dt + 0.5 * a * dt - v).squaredNorm();
      ++count;
    }
    prev_meas = meas;
  }
  err_f = std::sqrt(err_f / count), err_d = std::sqrt(err_d / count);
  EXPECT_LT(err_f, 0.03);
  EXPECT_GT(err_d, 0.15);  // sqrt(2) * 0.01 / 0.1 * sqrt(3) axes
}

// Two parallel walls leave roll free: the IMU prior holds the predicted roll there, and with
// kappa = 0 the result is plain ICP.
TEST(Registration, MotionPriorHoldsWhatIcpCannotSee) {
  std::mt19937 rng(12);
  VoxelHashMap map(0.5, 100.0, 20);
  map.add_points(two_walls(rng, 3.0, 25.0, 12.0, 60000));
  const auto scan = double_downsample(two_walls(rng, 3.0, 8.0, 3.0, 20000), 0.5).second;
  const SE3 truth;  // level, at the origin
  const SE3 guess(rpy(2.0 * kDeg, 0, 0), Vector3d(0.1, 0, 0));
  IcpOptions opt;
  opt.max_correspondence_distance = 1.0;
  opt.kernel_scale = 0.3;
  MotionPrior prior;
  prior.enabled = true;
  prior.T_pred = SE3(rpy(0.5 * kDeg, 0, 0), Vector3d(0.1, 0, 0));  // the IMU says: 0.5 deg roll
  prior.kappa_rotation = 10.0;
  prior.kappa_translation = 0.0;
  const auto with = register_points(scan, map, guess, opt, {}, prior);
  EXPECT_NEAR(roll_of(with.pose.so3()), 0.5 * kDeg, 0.05 * kDeg);
  EXPECT_LT(std::abs(with.pose.translation().x()), 0.01);  // x is ICP's: walls registered
  prior.kappa_rotation = 0.0;
  const auto plain = register_points(scan, map, guess, opt, {}, prior);
  EXPECT_EQ(plain.pose.matrix(), register_points(scan, map, guess, opt).pose.matrix());
  // A strong translation prior pulls x towards the prediction (1 / (1 + kappa) of the way to ICP).
  prior.kappa_translation = 9.0;
  const auto pulled = register_points(scan, map, guess, opt, {}, prior);
  EXPECT_NEAR(pulled.pose.translation().x(), 0.09, 0.02);
}

TEST(AdaptiveThreshold, CountsMovingScansAndKeepsAFloor) {
  AdaptiveThreshold th(2.0, 0.1, 60.0, 0.05);
  EXPECT_EQ(th.threshold(), 2.0);
  th.update(SE3(SO3(), Vector3d(0.01, 0, 0)), SE3(SO3(), Vector3d(0.05, 0, 0)));  // standing: ignored
  EXPECT_EQ(th.threshold(), 2.0);
  th.update(SE3(SO3(), Vector3d(0.02, 0, 0)), SE3(SO3(), Vector3d(0.12, 0, 0)));  // moving, good prediction
  EXPECT_DOUBLE_EQ(th.threshold(), 0.05);                                        // floor
  th.update(SE3(SO3(), Vector3d(0.2, 0, 0)), SE3(SO3(), Vector3d(0.12, 0, 0)));
  EXPECT_NEAR(th.threshold(), std::sqrt((0.02 * 0.02 + 0.2 * 0.2) / 2), 1e-12);
}

TEST(Registration, RecoversKnownTransform) {
  std::mt19937 rng(7);
  const auto world = structured_scene(rng);
  const SE3 T_true(rpy(1.0 * kDeg, -1.5 * kDeg, 5.0 * kDeg), Vector3d(0.4, -0.3, 0.1));
  VoxelHashMap map(0.5, 100.0, 20);
  map.add_points(world);
  std::vector<Vector3d> scan;
  const SE3 T_inv = T_true.inverse();
  for (const auto& p : world) scan.push_back(T_inv * p);
  const auto kp = double_downsample(scan, 0.5).second;
  IcpOptions opt;
  opt.max_correspondence_distance = 6.0;  // KISS-ICP start: 3 sigma, sigma = initial_threshold 2
  opt.kernel_scale = 2.0 / 3.0;
  const auto r = register_points(kp, map, SE3(), opt);
  const SE3 E = T_true.inverse() * r.pose;
  EXPECT_TRUE(r.converged);
  EXPECT_LT(E.translation().norm(), 0.01);
  EXPECT_LT(E.so3().log().norm(), 0.1 * kDeg);
  // Deterministic reduction: the same answer bit for bit.
  EXPECT_EQ(register_points(kp, map, SE3(), opt).pose.matrix(), r.pose.matrix());
}

// Eq. 13-15: between two parallel walls roll (about the wall normal) is unconstrained by
// ICP; the gravity term pulls a biased roll back to the truth.
TEST(Registration, GravityTermPullsTiltedEstimateBack) {
  std::mt19937 rng(11);
  VoxelHashMap map(0.5, 100.0, 20);
  map.add_points(two_walls(rng, 3.0, 25.0, 12.0, 60000));
  const auto scan = double_downsample(two_walls(rng, 3.0, 8.0, 3.0, 20000), 0.5).second;
  const SE3 guess(rpy(3.0 * kDeg, 0, 0), Vector3d::Zero());
  IcpOptions opt;
  opt.max_correspondence_distance = 1.0;
  opt.kernel_scale = 0.3;
  GravityPrior g;
  g.enabled = true;
  g.acc_B = Vector3d(0, 0, 9.81);  // the truth is level
  const auto with = register_points(scan, map, guess, opt, g);
  const auto without = register_points(scan, map, guess, opt);
  EXPECT_GT(with.beta, 0.0);
  EXPECT_LT(std::abs(roll_of(with.pose.so3())), 0.05 * kDeg);
  EXPECT_GT(std::abs(roll_of(without.pose.so3())), 1.5 * kDeg);
  // Walls stay registered either way (x translation, yaw constrained).
  EXPECT_LT(std::abs(with.pose.translation().x()), 0.02);
}

TEST(Odometry, InitialisesRollPitchFromStandstill) {
  const SO3 R_true = rpy(4.0 * kDeg, -3.0 * kDeg, 0.0);
  const SE3 T_base_imu(rpy(0.0, 0.0, M_PI / 2), Vector3d(0.1, 0.0, 0.2));
  const Vector3d bias(0.002, -0.001, 0.003);
  std::vector<ImuSample> imu;
  for (int i = 0; i < 200; ++i) {
    ImuSample s;
    s.t = 0.005 * i;
    s.acc = T_base_imu.so3().inverse() * (R_true.inverse() * Vector3d(0, 0, 9.81));
    s.gyro = bias;
    imu.push_back(s);
  }
  PointCloud scan;
  scan.stamp = 0.9;
  std::mt19937 rng(2);
  scan.xyz = two_walls(rng, 3.0, 5.0, 2.0, 2000);
  scan.time.assign(scan.size(), 0.05f);
  LidarInertialOdometry odo(OdometryConfig{}, SE3(), T_base_imu);
  const FrameResult r = odo.register_frame(scan, imu);
  EXPECT_TRUE(r.first_frame);
  EXPECT_TRUE(odo.initialised());
  // Gravity direction in the base frame matches the truth (yaw is free).
  EXPECT_LT((r.pose.so3().inverse() * Vector3d::UnitZ() - R_true.inverse() * Vector3d::UnitZ()).norm(), 1e-9);
  EXPECT_NEAR(roll_of(r.pose.so3()), 4.0 * kDeg, 1e-9);
  EXPECT_LT((odo.gyro_bias() - bias).norm(), 1e-12);
  // Standing still on the next frames: no motion, no IMU gap.
  std::vector<ImuSample> more;
  for (int i = 200; i < 220; ++i) {
    ImuSample s = imu[0];
    s.t = 0.005 * i;
    more.push_back(s);
  }
  PointCloud scan2 = scan;
  scan2.stamp = 1.0;
  const FrameResult r2 = odo.register_frame(scan2, more);
  EXPECT_TRUE(r2.imu_used);
  EXPECT_FALSE(r2.imu_gap);
  EXPECT_LT(r2.pose.translation().x(), 1e-3);
  // An IMU gap: constant velocity, flagged.
  PointCloud scan3 = scan;
  scan3.stamp = 1.5;
  const FrameResult r3 = odo.register_frame(scan3, {});
  EXPECT_TRUE(r3.imu_gap);
  EXPECT_FALSE(r3.imu_used);
}

// End to end on a short simulated ugv-trail sequence built in memory.
class EndToEnd : public ::testing::Test {
 protected:
  using Data = sylva::testing::SimulatedRun;
  static Data* data_;
  static void SetUpTestSuite() {
    sim::Preset p = sim::preset("ugv-trail");
    // Seed 6: seed 5's first 5 m became a corridor where nothing but the motion model fixes the
    // forward translation once the trail was cleared to 1.2 m (LiDAR-only error 1.07 m while
    // accelerating, 0.026 m with the IMU; docs/RESULTS.md).
    p.world.seed = 6;
    p.world.size_m = 100.0;
    p.trajectory.standstill_s = 1.0;
    data_ = sylva::testing::simulate_run(p, 60, 5, 6, 1000).release();
  }
  static void TearDownTestSuite() { delete data_, data_ = nullptr; }

  // Runs the pipeline; returns the final position error after aligning the first pose.
  static double run(bool use_imu, double* path_length) {
    OdometryConfig cfg;
    cfg.use_imu = use_imu;
    LidarInertialOdometry odo(cfg, data_->preset.T_base_lidar, data_->preset.T_base_imu);
    std::size_t next = 0;
    double total_s = 0.0, max_err = 0.0, err = 0.0;
    int gaps = 0, degenerate = 0;
    double iters = 0, kps = 0;
    int grav = 0;
    SE3 align;
    *path_length = 0.0;
    Vector3d prev_gt = Vector3d::Zero();
    for (std::size_t k = 0; k < data_->scans.size(); ++k) {
      const PointCloud& scan = data_->scans[k];
      const double t_end = scan.stamp + double(*std::max_element(scan.time.begin(), scan.time.end()));
      std::vector<ImuSample> imu;
      while (next < data_->imu.size() && data_->imu[next].t <= t_end) imu.push_back(data_->imu[next++]);
      const auto t0 = std::chrono::steady_clock::now();
      const FrameResult r = odo.register_frame(scan, imu);
      total_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      gaps += r.imu_gap;
      degenerate += r.degeneracy.degenerate;
      grav += r.gravity_term;
      iters += r.iterations, kps += double(r.keypoints.size());
      const SE3 gt = data_->traj->at(r.time).pose;
      if (k == 0) align = gt * r.pose.inverse(), prev_gt = gt.translation();
      *path_length += (gt.translation() - prev_gt).norm();
      prev_gt = gt.translation();
      err = ((align * r.pose).translation() - gt.translation()).norm();
      max_err = std::max(max_err, err);
    }
    EXPECT_EQ(gaps, 0);
    EXPECT_EQ(degenerate, 0);  // a forest trail constrains every direction (issue 24: <= 1 % of frames)
    std::printf("[ odometry ] use_imu=%d: %zu frames, %.2f m, final error %.3f m, max %.3f m, %.1f ms/frame,"
                " %.1f iterations, %.0f keypoints, gravity term on %d frames\n",
                int(use_imu), data_->scans.size(), *path_length, err, max_err,
                1e3 * total_s / double(data_->scans.size()), iters / double(data_->scans.size()),
                kps / double(data_->scans.size()), grav);
    return err;
  }
};
EndToEnd::Data* EndToEnd::data_ = nullptr;

TEST_F(EndToEnd, WithImu) {
  double len = 0;
  EXPECT_LT(run(true, &len), 0.1);
  EXPECT_GT(len, 4.0);
}

TEST_F(EndToEnd, WithoutImu) {
  double len = 0;
  EXPECT_LT(run(false, &len), 0.3);
}

TEST(VoxelHashMap, NearestNeighbourMatchesBruteForce) {
  // Dense reference: whenever the true nearest map point is closer than one voxel, it lies
  // in the 27 voxels searched, so the pruned search must find exactly that distance.
  std::mt19937_64 g(3);
  auto u = [&](double a, double b) { return a + (b - a) * double(g() >> 11) * 0x1.0p-53; };
  VoxelHashMap map(0.5, 3.0, 20);  // prune radius 3 m, used at the end
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 20000; ++i) pts.emplace_back(u(-5, 5), u(-5, 5), u(-1, 1));
  map.add_points(pts);
  const std::vector<Eigen::Vector3d> stored = map.point_cloud();
  ASSERT_EQ(stored.size(), map.num_points());
  int checked = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d q(u(-6, 6), u(-6, 6), u(-1.5, 1.5));
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : stored) best = std::min(best, (p - q).norm());
    const auto [nn, d] = map.closest_neighbor(q);
    if (best < 0.5) {
      EXPECT_DOUBLE_EQ(d, best);
      EXPECT_DOUBLE_EQ((nn - q).norm(), best);
      ++checked;
    } else {
      EXPECT_GE(d, best);
    }
  }
  EXPECT_GT(checked, 1000);
  // Pruning keeps the map consistent: far voxels go, near ones stay searchable.
  const std::size_t before = map.num_voxels();
  map.remove_far(Eigen::Vector3d(4, 4, 0));
  EXPECT_LT(map.num_voxels(), before / 2);
  EXPECT_GT(map.num_voxels(), 0u);
  for (const auto& p : map.point_cloud()) EXPECT_EQ(map.closest_neighbor(p).second, 0.0);
}
