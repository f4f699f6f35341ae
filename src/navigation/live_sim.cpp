#include "sylva/navigation/live_sim.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "sylva/core/error.hpp"
#include "sylva/sim/random.hpp"

namespace sylva::navigation {
namespace {

constexpr int kSubsteps = 10;  // platform and judge steps per scan period

double half_footprint(const sim::Preset& p) { return p.platform == sim::Platform::Harvester ? 1.5 : 0.4; }

}  // namespace

LiveSimulator::LiveSimulator(const sim::Preset& preset, std::uint64_t seed, double distance, const PlatformLimits& limits,
                             const InterventionConfig& interventions)
    : preset_(preset), seed_(seed), lidar_(sim::lidar_model(preset.lidar)), limits_(limits), log_(interventions) {
  if (!(distance > 0.0)) throw Error("--distance must be positive");
  preset_.world.seed = seed;
  period_ = 1.0 / lidar_.rate_hz;
  world_ = std::make_unique<sim::World>(sim::generate_world(preset_.world));
  if (world_->trails.empty() || world_->trails.front().size() < 2) throw Error("the world has no trail to drive");
  scene_ = std::make_unique<sim::Scene>(*world_);
  trail_ = Route(world_->trails.front());
  const double length = std::min(distance, trail_.length() - 1.0);
  std::vector<Eigen::Vector2d> part;
  for (double s = 0.0; s < length; s += 0.5) part.push_back(trail_.point(s));
  part.push_back(trail_.point(length));
  route_ = Route(std::move(part));
  judge_ = std::make_unique<CollisionJudge>(sim::low_obstacles(*world_, preset_.robot_height_m, false),
                                            Footprint{preset_.footprint_length_m, preset_.footprint_width_m});
  // At rest at the trail's start, heading along its first 2 m.
  const Eigen::Vector2d a = trail_.point(0.0), d = trail_.point(2.0) - a;
  state_.x = a.x(), state_.y = a.y(), state_.yaw = std::atan2(d.y(), d.x());
  for (int k = 0; k < 3; ++k) push_control_point();  // control points at -2T, -T, 0 (sim/trajectory.cpp)
  trajectory_ = sim::PlatformTrajectory::from_control_points(
      {ctrl_pos_[0], ctrl_pos_[1], ctrl_pos_[2], ctrl_pos_[2]}, {ctrl_rpy_[0], ctrl_rpy_[1], ctrl_rpy_[2], ctrl_rpy_[2]},
      period_);
  imu_ = std::make_unique<sim::ImuSimulator>(preset_.T_base_imu, preset_.imu_rate_hz, preset_.imu_noise,
                                             sim::stream_seed(seed, 1), 0.0);
  start_pose_ = trajectory_.at(0.0).pose;
  truth_.push_back({0.0, state_, false});
}

LiveSimulator::~LiveSimulator() = default;

// The platform state as a B-spline control point: on the terrain, wheels on the ground.
void LiveSimulator::push_control_point() {
  const double z = world_->terrain.height(state_.x, state_.y) + preset_.trajectory.base_height_m;
  const Eigen::Vector2d rp = sim::terrain_roll_pitch(world_->terrain, state_.xy(), state_.yaw, half_footprint(preset_));
  ctrl_pos_.emplace_back(state_.x, state_.y, z);
  ctrl_rpy_.emplace_back(rp.x(), rp.y(), state_.yaw);
}

std::vector<sim::ObstacleDisc> LiveSimulator::people_at(double t) const {
  std::vector<sim::ObstacleDisc> out;
  for (const sim::WalkingPerson& p : world_->people)
    out.push_back({p.pose_at(t, world_->terrain).translation().head<2>(), 0.3, id(SemanticClass::Dynamic)});
  return out;
}

SE3 LiveSimulator::pose_at(double t) const { return trajectory_.at(t).pose; }

PointCloud LiveSimulator::advance(const VelocityCommand& command, std::vector<ImuSample>& imu) {
  const double t0 = time(), dt = period_ / kSubsteps;
  bool collided = false;
  for (int i = 0; i < kSubsteps && !collided; ++i) {
    const double t = t0 + (i + 1) * dt;
    const std::optional<VelocityCommand> op = log_.operator_command(state_, limits_);
    const PlatformState next = step(state_, op.value_or(command), limits_, dt);
    // The footprint touching a rigid object stops the robot where it touched (not while the
    // operator drives it back out).
    const std::optional<sim::ObstacleDisc> hit = op ? std::nullopt : judge_->contact(next, people_at(t));
    collided = hit.has_value();
    driven_m_ += (next.xy() - state_.xy()).norm();
    state_ = next;
    if (collided) state_.v = 0.0, state_.omega = 0.0;
    log_.observe(t, state_, route_.progress(state_.xy()), collided, hit ? class_name(hit->label) : "");
    truth_.push_back({t, state_, op.has_value()});
  }
  push_control_point();
  trajectory_ = sim::PlatformTrajectory::from_control_points(ctrl_pos_, ctrl_rpy_, period_);
  const double ts = t0;
  scene_->set_time(ts + 0.5 * period_);
  const SE3 T_base_lidar = preset_.T_base_lidar;
  const auto sensor_pose = [&](double t) { return trajectory_.at(t).pose * T_base_lidar; };
  PointCloud scan = sim::simulate_scan(*scene_, lidar_, sensor_pose, ts, sim::stream_seed(seed_, 1000 + step_));
  scan.label.clear();  // the robot never sees the simulator's classes
  imu = imu_->sample_until(trajectory_, ts + period_);
  ++step_;
  return scan;
}

}  // namespace sylva::navigation
