#pragma once
// A short simulated sequence built in memory for odometry tests (no files): the preset's world,
// its trajectory from the start of trail 0, LiDAR scans and IMU samples.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <vector>

#include "sylva/core/imu_sample.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/sim/imu.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/scene.hpp"
#include "sylva/sim/sequence.hpp"
#include "sylva/sim/trajectory.hpp"
#include "sylva/sim/world.hpp"

namespace sylva::testing {

struct SimulatedRun {
  sim::Preset preset;
  std::vector<PointCloud> scans;
  std::vector<ImuSample> imu;
  std::unique_ptr<sim::PlatformTrajectory> traj;
};

// seeds: trajectory, IMU noise, and the first scan's noise (one more per scan).
inline std::unique_ptr<SimulatedRun> simulate_run(const sim::Preset& preset, int frames, std::uint64_t traj_seed,
                                                  std::uint64_t imu_seed, std::uint64_t scan_seed) {
  const auto t0 = std::chrono::steady_clock::now();
  auto d = std::make_unique<SimulatedRun>();
  d->preset = preset;
  const sim::Preset& p = d->preset;
  const sim::World world = sim::generate_world(p.world);
  sim::Scene scene(world);
  const sim::LidarModel lidar = sim::lidar_model(p.lidar);
  const double period = 1.0 / lidar.rate_hz;
  d->traj = std::make_unique<sim::PlatformTrajectory>(
      sim::PlatformTrajectory::plan(world, p.platform, p.trajectory, frames * period + 1.0, traj_seed));
  d->imu = sim::simulate_imu(*d->traj, p.T_base_imu, p.imu_rate_hz, p.imu_noise, imu_seed, 0.0,
                             frames * period + 1.5 / p.imu_rate_hz);
  const auto sensor_pose = [&](double t) { return d->traj->at(t).pose * p.T_base_lidar; };
  for (int k = 0; k < frames; ++k) {
    scene.set_time(k * period + 0.5 * period);
    d->scans.push_back(sim::simulate_scan(scene, lidar, sensor_pose, k * period, scan_seed + std::uint64_t(k)));
  }
  std::printf("[ sim      ] %s, %d frames simulated in %.2f s\n", p.name.c_str(), frames,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return d;
}

}  // namespace sylva::testing
