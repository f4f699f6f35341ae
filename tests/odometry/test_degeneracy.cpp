// Degeneracy of a registration (issue 24): an analytic corridor and box, then the simulated corridor
// (ugv-corridor preset) end to end, with and without the IMU.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "sylva/odometry/degeneracy.hpp"
#include "sylva/odometry/odometry.hpp"
#include "sylva/odometry/voxel_hash_map.hpp"
#include "sylva/sim/sequence.hpp"
#include "simulated_run.hpp"

using namespace sylva;
using namespace sylva::odometry;
using Eigen::Vector3d;

namespace {

// Points on the ground z = 0 and two walls y = +-2.5 over x in [-20, 20] (a corridor along x); with
// `end_wall`, also a wall x = 6 across it (a box). Sampled every 0.25 m with 1 cm noise; the walls
// keep 0.75 m from each other and the ground, so that no 0.5 m neighbourhood holds two surfaces.
std::vector<Vector3d> corridor_points(bool end_wall) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 0.01);
  std::vector<Vector3d> pts;
  for (double x = -20; x <= 20; x += 0.25) {
    for (double y = -2; y <= 2; y += 0.25) pts.emplace_back(x, y, n(rng));
    for (double z = 0.75; z <= 2.5; z += 0.25) pts.emplace_back(x, -2.5 + n(rng), z), pts.emplace_back(x, 2.5 + n(rng), z);
  }
  if (end_wall)
    for (double y = -1.5; y <= 1.5; y += 0.25)
      for (double z = 0.75; z <= 2.5; z += 0.25) pts.emplace_back(6 + n(rng), y, z);
  return pts;
}

// expected_ratio: the analytic translation ratio, each keypoint's unit normal on its own axis
// (end wall: x, banks: y, ground: z), so the eigenvalues are the surfaces' shares of the keypoints.
Degeneracy assess(bool end_wall, double* expected_ratio = nullptr) {
  const std::vector<Vector3d> pts = corridor_points(end_wall);
  VoxelHashMap map(0.5, 100.0, 20);  // neighbourhoods of 0.5 m: few straddle two surfaces
  map.add_points(pts);
  std::vector<Vector3d> keypoints;  // the same surfaces, seen from the origin within 12 m
  Eigen::Vector3d share = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < pts.size(); i += 3) {
    if (pts[i].norm() >= 12) continue;
    keypoints.push_back(pts[i]);
    share[std::abs(pts[i].y()) > 2.4 ? 1 : pts[i].z() > 0.5 ? 0 : 2] += 1.0;
  }
  if (expected_ratio) *expected_ratio = share.minCoeff() / share.maxCoeff();
  return assess_degeneracy(keypoints, map, SE3(), Vector3d(0, 0, 1), 0.5, DegeneracyOptions{});
}

}  // namespace

TEST(Degeneracy, CorridorIsDegenerateAlongItsAxis) {
  const Degeneracy d = assess(false);
  ASSERT_TRUE(d.assessed);
  EXPECT_TRUE(d.translation_degenerate);
  EXPECT_TRUE(d.degenerate);
  EXPECT_GT(std::abs(d.weak_translation.x()), 0.99);
  // Nothing constrains x: the weakest eigenvalue is the noise's share, far below the others.
  EXPECT_LT(d.translation_ratio(), 0.01);
  EXPECT_NEAR(d.translation_eigenvalues.sum(), 1.0, 1e-9);  // unit normals: trace 1 per plane
  // The covariance says the same: x is orders of magnitude less certain than y and z.
  EXPECT_GT(d.covariance(0, 0), 100.0 * d.covariance(1, 1));
  EXPECT_GT(d.covariance(0, 0), 100.0 * d.covariance(2, 2));
}

TEST(Degeneracy, WallAcrossMakesItWellConstrained) {
  double expected = 0.0;
  const Degeneracy d = assess(true, &expected);
  ASSERT_TRUE(d.assessed);
  EXPECT_FALSE(d.degenerate);
  // The end wall's share of the keypoints against the ground's.
  EXPECT_NEAR(d.translation_ratio(), expected, 0.1 * expected);
  EXPECT_GT(std::abs(d.weak_translation.x()), 0.9);
}

TEST(Degeneracy, HoldKeepsThePriorAlongTheWeakDirectionOnly) {
  Degeneracy d;
  d.degenerate = d.translation_degenerate = true;
  d.weak_translation = Vector3d(1, 0, 0);
  const SE3 predicted(SO3(), Vector3d(1.0, 2.0, 3.0));
  const SE3 registered(SO3::exp(Vector3d(0.0, 0.0, 0.02)), Vector3d(1.3, 2.1, 2.9));
  const SE3 held = hold_degenerate_directions(registered, predicted, d);
  EXPECT_NEAR(held.translation().x(), 1.0, 1e-12);  // the prior's
  EXPECT_NEAR(held.translation().y(), 2.1, 1e-12);  // ICP's
  EXPECT_NEAR(held.translation().z(), 2.9, 1e-12);
  EXPECT_NEAR((held.so3().inverse() * registered.so3()).log().norm(), 0.0, 1e-12);
  d.degenerate = d.translation_degenerate = false;
  EXPECT_NEAR((hold_degenerate_directions(registered, predicted, d).translation() - registered.translation()).norm(), 0.0, 0.0);
}

// The simulated corridor: a straight road sunk between uniform banks (sim preset ugv-corridor).
class Corridor : public ::testing::Test {
 protected:
  using Data = sylva::testing::SimulatedRun;
  static Data* data_;
  static void SetUpTestSuite() {
    sim::Preset p = sim::preset("ugv-corridor");
    p.world.seed = 411;
    p.trajectory.standstill_s = 1.0;
    data_ = sylva::testing::simulate_run(p, 80, 411, 411, 2000).release();
  }
  static void TearDownTestSuite() { delete data_, data_ = nullptr; }

  struct Outcome {
    double final_error = 0.0;     // m, position after aligning the first pose
    double flagged_along = 0.0;   // share of frames after the first flagged with the weak direction along the road
  };
  static Outcome run(bool use_imu, bool hold) {
    OdometryConfig cfg;
    cfg.use_imu = use_imu;
    cfg.degeneracy_hold = hold;
    LidarInertialOdometry odo(cfg, data_->preset.T_base_lidar, data_->preset.T_base_imu);
    std::size_t next = 0, along = 0, assessed = 0;
    SE3 align;
    Outcome out;
    for (std::size_t k = 0; k < data_->scans.size(); ++k) {
      const PointCloud& scan = data_->scans[k];
      const double t_end = scan.stamp + double(*std::max_element(scan.time.begin(), scan.time.end()));
      std::vector<ImuSample> imu;
      while (next < data_->imu.size() && data_->imu[next].t <= t_end) imu.push_back(data_->imu[next++]);
      const FrameResult r = odo.register_frame(scan, imu);
      const SE3 gt = data_->traj->at(r.time).pose;
      if (k == 0) align = gt * r.pose.inverse();
      out.final_error = ((align * r.pose).translation() - gt.translation()).norm();
      if (k == 0) continue;
      // The road runs along the world's x axis; the odometry frame is yaw-aligned with it at the start.
      const Vector3d road = align.so3().inverse() * Vector3d::UnitX();
      ++assessed;
      along += r.degeneracy.degenerate && std::abs(r.degeneracy.weak_translation.dot(road)) > std::cos(0.5);
    }
    out.flagged_along = double(along) / double(assessed);
    std::printf("[ corridor ] use_imu=%d hold=%d: final error %.3f m, %.1f %% of frames flagged along the road\n",
                int(use_imu), int(hold), out.final_error, 100.0 * out.flagged_along);
    return out;
  }
};
Corridor::Data* Corridor::data_ = nullptr;

TEST_F(Corridor, LidarOnlyFlagsTheRoadDirection) {
  // Every frame sees only the road and its banks: translation along the road is unobservable.
  EXPECT_GE(run(false, true).flagged_along, 0.9);
}

TEST_F(Corridor, ImuCarriesThePoseThrough) {
  const Outcome held = run(true, true);
  EXPECT_GE(held.flagged_along, 0.9);
  EXPECT_LT(held.final_error, 0.10);  // 0.046 m on this seed (issue 24: <= 0.10 m; other seeds in docs/RESULTS.md)
  // Without the hold, point-to-point ICP slides back along the banks and drags the velocity with it.
  EXPECT_GT(run(true, false).final_error, 2.0 * held.final_error);
}
