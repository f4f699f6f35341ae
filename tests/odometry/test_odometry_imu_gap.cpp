// Fault injection (issue 26): the IMU stops for 5 s while a backpack operator walks through the
// forest. The odometry must keep going on LiDAR alone (refine_lidar_only), pick the IMU up again
// when it returns, and stay within 2x the ATE of the same run without the gap. A short
// backpack-forest sequence (XT32, bobbing gait, yaw sway) is simulated in memory once.
#include <algorithm>
#include <cstdio>
#include <memory>

#include <gtest/gtest.h>

#include "sylva/eval/trajectory_metrics.hpp"
#include "sylva/odometry/odometry.hpp"
#include "sylva/sim/sequence.hpp"
#include "simulated_run.hpp"

using namespace sylva;
using namespace sylva::odometry;

namespace {

constexpr int kFrames = 130;        // 13 s at 10 Hz: 2 s standstill, 2 s ramp, then walking at 1.2 m/s
constexpr double kGapStart = 4.5;   // s, at cruise speed
constexpr double kGapLength = 5.0;  // s: ~50 scans without IMU

using Sequence = sylva::testing::SimulatedRun;

const Sequence& backpack_sequence() {
  static const std::unique_ptr<Sequence> seq = [] {
    sim::Preset p = sim::preset("backpack-forest");
    p.world.seed = 26;
    p.world.size_m = 80.0;  // the walk covers ~15 m from the centre
    return sylva::testing::simulate_run(p, kFrames, 26, 27, 2600);
  }();
  return *seq;
}

struct GapRun {
  double ate = 0.0, max_error = 0.0;  // ATE after SE(3) alignment; largest error, first pose aligned
  int gap_frames = 0, imu_frames_after_gap = 0;
};

// The odometry on the sequence with the IMU samples in (gap_start, gap_start + gap_length] dropped,
// as a stopped IMU driver would; scans and samples handed over as `sylva odometry` does.
GapRun run_odometry(const OdometryConfig& cfg, double gap_start, double gap_length) {
  const Sequence& s = backpack_sequence();
  LidarInertialOdometry odo(cfg, s.preset.T_base_lidar, s.preset.T_base_imu);
  io::Trajectory truth, est;
  GapRun out;
  SE3 align;
  std::size_t next = 0;
  for (std::size_t k = 0; k < s.scans.size(); ++k) {
    const PointCloud& scan = s.scans[k];
    const double t_end = scan.stamp + double(*std::max_element(scan.time.begin(), scan.time.end()));
    std::vector<ImuSample> imu;
    for (; next < s.imu.size() && s.imu[next].t <= t_end; ++next)
      if (!(s.imu[next].t > gap_start && s.imu[next].t <= gap_start + gap_length)) imu.push_back(s.imu[next]);
    const FrameResult r = odo.register_frame(scan, imu);
    const SE3 gt = s.traj->at(r.time).pose;
    if (k == 0) align = gt * r.pose.inverse();
    out.max_error = std::max(out.max_error, ((align * r.pose).translation() - gt.translation()).norm());
    out.gap_frames += r.imu_gap;
    out.imu_frames_after_gap += r.imu_used && r.time > gap_start + gap_length;
    truth.stamps.push_back(r.time), truth.poses.push_back(gt);
    est.stamps.push_back(r.time), est.poses.push_back(r.pose);
  }
  out.ate = eval::odometry_block(truth, est)["ate_rmse_m"].get<double>();
  std::printf("[ odometry ] gap %.1f s: ATE %.4f m, max error %.3f m, %d IMU-gap frames, %d IMU frames after it\n",
              gap_length, out.ate, out.max_error, out.gap_frames, out.imu_frames_after_gap);
  return out;
}

}  // namespace

TEST(ImuGapFaultInjection, FiveSecondsWhileWalking) {
  const OdometryConfig cfg;  // the defaults, IMU on
  const GapRun full = run_odometry(cfg, kGapStart, 0.0);
  const GapRun gap = run_odometry(cfg, kGapStart, kGapLength);
  EXPECT_EQ(full.gap_frames, 0);
  // Every scan whose interval reaches into the gap falls back to LiDAR only.
  EXPECT_GE(gap.gap_frames, 50);
  EXPECT_LE(gap.gap_frames, 52);
  // The IMU is picked up again when it returns: every scan after the gap but the first uses it.
  const int after = kFrames - int((kGapStart + kGapLength) * 10.0);
  EXPECT_GE(gap.imu_frames_after_gap, after - 1);
  // No divergence (largest error 0.14 m, 0.09 m without the gap), and the bound: ATE
  // within 2x of the run without the gap (measured 1.7x, docs/RESULTS.md "Odometry").
  EXPECT_LT(gap.max_error, 0.2);
  EXPECT_LT(gap.ate, 2.0 * full.ate);
  // The bound bites: KISS-ICP's single registration on the constant-velocity deskew as the
  // fallback (no re-deskew) gives 3x the ATE without the gap.
  OdometryConfig kiss = cfg;
  kiss.lidar_only_deskew_iterations = 0;
  EXPECT_GT(run_odometry(kiss, kGapStart, kGapLength).ate, 2.0 * full.ate);
}
