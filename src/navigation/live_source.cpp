#include "live_source.hpp"

#include <chrono>

#include "sylva/core/error.hpp"

namespace sylva::navigation {

void Handshake::issue(std::size_t k, const VelocityCommand& c) {
  {
    std::lock_guard lock(mutex_);
    commands_[k] = c;
  }
  cv_.notify_all();
}

VelocityCommand Handshake::wait(std::size_t k) {
  std::unique_lock lock(mutex_);
  const bool issued = cv_.wait_for(lock, std::chrono::minutes(5), [&] { return !commands_.empty() && commands_.rbegin()->first >= k; });
  if (!issued) return {};
  auto it = commands_.upper_bound(k);
  return it == commands_.begin() ? VelocityCommand{} : std::prev(it)->second;
}

LiveSource::LiveSource(LiveSimulator& sim, Handshake& handshake, std::size_t max_frames)
    : sim_(sim), handshake_(handshake) {
  const sim::Preset& p = sim.preset();
  info_.path = "simulator:" + p.name;
  info_.kind = "sylva simulator (live)";
  info_.frames = max_frames;
  info_.period = sim.period();
  info_.T_base_lidar = p.T_base_lidar;
  info_.T_base_imu = p.T_base_imu;
  info_.lidar_min_range = sim.lidar().min_range;
  info_.robot_height = p.robot_height_m;
}

PointCloud LiveSource::read_scan(std::size_t k) const {
  if (k != sim_.steps()) throw Error("live simulator: scans are simulated in order");
  const VelocityCommand c = handshake_.wait(k);
  std::vector<ImuSample> imu;
  PointCloud scan = sim_.advance(c, imu);
  imu_.insert(imu_.end(), imu.begin(), imu.end());
  return scan;
}

}  // namespace sylva::navigation
