#pragma once
// The simulator run live for `sylva navigate` (issue 23): the world of a preset and seed, the
// platform driven by the robot's commands one scan period at a time (or by the operator during an
// intervention), its pose on the terrain as a C2 B-spline (sim::PlatformTrajectory, so that the IMU
// and the LiDAR skew follow the motion exactly as in `sylva simulate`), the LiDAR and IMU at the
// true pose, and the truth's judge. Nothing here is visible to the robot but the sensor data.
#include <cstdint>
#include <memory>
#include <vector>

#include "sylva/core/imu_sample.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/navigation/judge.hpp"
#include "sylva/navigation/platform.hpp"
#include "sylva/navigation/route.hpp"
#include "sylva/sim/imu.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/scene.hpp"
#include "sylva/sim/sequence.hpp"

namespace sylva::navigation {

struct TruthSample {
  double t = 0.0;
  PlatformState state;
  bool operator_driving = false;
};

class LiveSimulator {
 public:
  // The route is the world's first trail from its start, `distance` m of it (at most its length - 1 m).
  LiveSimulator(const sim::Preset& preset, std::uint64_t seed, double distance, const PlatformLimits& limits,
                const InterventionConfig& interventions = {});
  ~LiveSimulator();

  // Drives scan period k (the operator's command replaces `command` during an intervention) and
  // returns scan k (sensor frame, per-point times, no labels) and the IMU samples up to its end.
  PointCloud advance(const VelocityCommand& command, std::vector<ImuSample>& imu);

  double period() const { return period_; }
  std::size_t steps() const { return step_; }
  double time() const { return double(step_) * period_; }
  SE3 pose_at(double t) const;  // true base pose, t within the driven time
  const SE3& start_pose() const { return start_pose_; }  // at rest there for the standstill
  const PlatformState& state() const { return state_; }
  const sim::World& world() const { return *world_; }
  const sim::Preset& preset() const { return preset_; }
  const sim::LidarModel& lidar() const { return lidar_; }
  const Route& trail() const { return trail_; }  // the whole trail centre line
  const Route& route() const { return route_; }  // the part to drive
  const InterventionLog& interventions() const { return log_; }
  const CollisionJudge& judge() const { return *judge_; }
  const std::vector<TruthSample>& truth() const { return truth_; }
  double driven_m() const { return driven_m_; }

 private:
  void push_control_point();
  std::vector<sim::ObstacleDisc> people_at(double t) const;

  sim::Preset preset_;
  std::uint64_t seed_;
  sim::LidarModel lidar_;
  PlatformLimits limits_;
  double period_ = 0.1;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::Scene> scene_;
  Route trail_, route_;
  std::unique_ptr<CollisionJudge> judge_;
  InterventionLog log_;
  PlatformState state_;
  std::vector<Eigen::Vector3d> ctrl_pos_, ctrl_rpy_;
  sim::PlatformTrajectory trajectory_;
  std::unique_ptr<sim::ImuSimulator> imu_;
  std::vector<TruthSample> truth_;
  SE3 start_pose_;
  std::size_t step_ = 0;
  double driven_m_ = 0.0;
};

}  // namespace sylva::navigation
