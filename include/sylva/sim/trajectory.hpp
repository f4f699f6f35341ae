#pragma once
// Smooth, physically plausible platform trajectories with analytic derivatives,
// so the IMU model and the ground-truth poses agree exactly (issue 3).
// Frames: world = navigation frame N, z up, gravity g^N = (0, 0, -9.81).
// base = platform base frame B (x forward, y left, z up).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/lie.hpp"
#include "sylva/sim/world.hpp"

namespace sylva::sim {

enum class Platform { Backpack, Ugv, Harvester };

struct MotionState {
  double t = 0.0;
  SE3 pose;                                             // T_world_base
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // world frame
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // world frame, kinematic (no gravity)
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();         // angular rate, base frame
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();         // angular acceleration, base frame
};

struct TrajectoryConfig {
  double standstill_s = 2.0;  // every trajectory starts at rest
  double speed_mps = 1.0;     // nominal forward speed (backpack 1.2, UGV 1.5, harvester 0.6)
  double base_height_m = 0.0; // base frame above the ground (backpack: ~1.3 m at the sensor)
  // Backpack gait: vertical bob and yaw oscillation (D4.4 Frontier backpack).
  double bob_amplitude_m = 0.0, bob_frequency_hz = 0.0;
  double yaw_sway_amplitude_rad = 0.0, yaw_sway_frequency_hz = 0.0;
  double max_yaw_rate = 1.0;  // rad/s, includes deliberate fast look-arounds for the backpack
  // Drive the trail there and back until the duration ends (rest at each end, then reverse
  // without turning): long runs that revisit the same area (issue 12, bounded memory).
  bool loop = false;
};

// Wheels on the ground: roll and pitch (rad) that put the base z axis on the terrain normal
// averaged over the footprint (the centre and four points `half` m ahead, behind and to the sides)
// for heading yaw.
Eigen::Vector2d terrain_roll_pitch(const Heightfield& terrain, const Eigen::Vector2d& xy, double yaw, double half);

// A C2 trajectory (cubic B-splines over position and roll/pitch/yaw, plus
// analytic gait terms). For ground platforms the base follows the terrain:
// wheels on the ground, roll and pitch from the terrain normal.
class PlatformTrajectory {
 public:
  // Follows world.trails[0] from its start for `duration_s` (standstill included).
  static PlatformTrajectory plan(const World& world, Platform platform, const TrajectoryConfig& config,
                                 double duration_s, std::uint64_t seed);
  // A trajectory from explicit samples of position and roll/pitch/yaw at a fixed knot
  // spacing (the B-spline control points), for tests.
  static PlatformTrajectory from_control_points(const std::vector<Eigen::Vector3d>& positions,
                                                const std::vector<Eigen::Vector3d>& rpy, double knot_dt);

  MotionState at(double t) const;  // t clamped to [0, duration]
  double duration() const { return duration_; }

 private:
  std::vector<Eigen::Vector3d> pos_ctrl_, rpy_ctrl_;
  double knot_dt_ = 1.0, duration_ = 0.0;
  TrajectoryConfig config_{};
};

}  // namespace sylva::sim
