// LiDAR-only odometry (issue 26): sweep registration with its own motion, the constant-velocity
// motion model and its restarts, the IMU-gap fallback; the degeneracy analysis (issue 24).
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sylva/odometry/preprocessing.hpp"
#include "sylva/odometry/sweep_registration.hpp"
#include "sylva/odometry/voxel_hash_map.hpp"

using namespace sylva;
using namespace sylva::odometry;
using Eigen::Vector3d;

namespace {

constexpr double kDeg = M_PI / 180.0;

// Ground, a wall and trunks around the origin (as test_odometry's structured scene).
std::vector<Vector3d> scene(std::mt19937& rng) {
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
  return out;
}

// The world seen by a spinning sensor moving from T_s to T_e during the sweep: each point's time
// is its azimuth (seen from the middle of the sweep) over 2 pi; points measured in the base frame
// at that time.
Sweep spin(const std::vector<Vector3d>& world, const SE3& T_s, const SE3& T_e) {
  const SE3 mid = interpolate(T_s, T_e, 0.5);
  std::vector<std::pair<double, Vector3d>> timed;
  for (const auto& w : world) {
    const Vector3d q = mid.inverse() * w;
    timed.emplace_back((std::atan2(q.y(), q.x()) + M_PI) / (2 * M_PI), w);
  }
  std::sort(timed.begin(), timed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  Sweep s;
  for (const auto& [a, w] : timed) s.alpha.push_back(a), s.points.push_back(interpolate(T_s, T_e, a).inverse() * w);
  return s;
}

Sweep keypoints_of(const Sweep& s, double voxel) {
  Sweep k;
  for (std::size_t i : double_downsample_indices(s.points, voxel).keypoints)
    k.points.push_back(s.points[i]), k.alpha.push_back(s.alpha[i]);
  return k;
}

}  // namespace

TEST(SweepRegistration, PlacesPointsByInterpolation) {
  std::mt19937 rng(3);
  const auto world = scene(rng);
  const SE3 T_s(SO3::exp(Vector3d(0, 0, 0.1)), Vector3d(1, 0, 0)), T_e(SO3::exp(Vector3d(0.01, 0, 0.2)), Vector3d(1.2, 0.1, 0));
  const Sweep s = spin(world, T_s, T_e);
  const auto placed = s.place(T_s, T_e);
  double worst = 0.0;
  std::vector<Vector3d> sorted_world;
  for (std::size_t i = 0; i < s.points.size(); ++i)
    worst = std::max(worst, (placed[i] - interpolate(T_s, T_e, s.alpha[i]) * s.points[i]).norm());
  EXPECT_LT(worst, 1e-9);
  const auto d = s.deskewed(T_s, T_e);
  for (std::size_t i = 0; i < d.size(); i += 97) EXPECT_LT((T_e * d[i] - placed[i]).norm(), 1e-9);
}

// The sweep's own motion is recovered whatever the start guess: a standing sensor from a guess that
// says it moved (the failure that a rigid re-deskew tied to the previous end fed back with gain -1).
TEST(SweepRegistration, RecoversStandstillFromAMovingGuess) {
  std::mt19937 rng(5);
  const auto world = scene(rng);
  VoxelHashMap map(0.5, 100.0, 20);
  map.add_points(world);
  const SE3 T;  // standing at the origin
  const Sweep keys = keypoints_of(spin(world, T, T), 0.5);
  IcpOptions opt;
  opt.max_correspondence_distance = 1.5;
  opt.kernel_scale = 0.5 / 3.0;
  opt.convergence_criterion = 1e-6;
  SweepPrior prior;  // the previous end: the truth
  for (const SE3& guess : {SE3(SO3::exp(Vector3d(0.01, 0, 0.02)), Vector3d(0.1, 0, 0.05)),
                           SE3(SO3::exp(Vector3d(-0.01, 0.005, -0.03)), Vector3d(-0.1, 0.05, -0.05))}) {
    const SweepResult r = register_sweep(keys, map, T, guess, opt, prior);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(r.end.translation().norm(), 0.005) << r.end.translation().transpose();
    EXPECT_LT(r.end.so3().log().norm(), 0.02 * kDeg);
    EXPECT_LT(r.start.translation().norm(), 0.005);
  }
}

// A sweep turning at 1 rad/s and walking at 1.2 m/s: start and end recovered from a guess with
// the previous (slower) motion.
TEST(SweepRegistration, RecoversTheSweepsOwnMotion) {
  std::mt19937 rng(6);
  const auto world = scene(rng);
  VoxelHashMap map(0.5, 100.0, 20);
  map.add_points(world);
  const SE3 T_s(SO3::exp(Vector3d(0, 0, 0.3)), Vector3d(0.5, 0.2, 0.0));
  const SE3 T_e = T_s * SE3(SO3::exp(Vector3d(0.005, -0.003, 0.1)), Vector3d(0.12, 0.0, 0.01));
  const Sweep keys = keypoints_of(spin(world, T_s, T_e), 0.5);
  IcpOptions opt;
  opt.max_correspondence_distance = 1.5;
  opt.kernel_scale = 0.5 / 3.0;
  opt.convergence_criterion = 1e-6;
  SweepPrior prior;
  prior.T_start = T_s;
  const SE3 guess = T_s * SE3(SO3::exp(Vector3d(0, 0, 0.05)), Vector3d(0.08, 0, 0));
  const SweepResult r = register_sweep(keys, map, T_s, guess, opt, prior);
  EXPECT_LT((T_e.inverse() * r.end).translation().norm(), 0.005);
  EXPECT_LT((T_e.inverse() * r.end).so3().log().norm(), 0.03 * kDeg);
  EXPECT_LT((T_s.inverse() * r.start).translation().norm(), 0.005);
}
