#pragma once
// The truth's side of closed-loop navigation (issue 23), what the robot never sees: a collision is
// the footprint touching a rigid object of the world (stem, log, rock, low branch: sim/obstacles,
// and a walking person); stuck is no progress along the route for stuck_s of driving. Either is an
// intervention: counted, then the operator drives the robot back back_m along its driven path (the
// sensors keep running, as in the trials of Overcoming Nature Table III) and autonomy goes on.
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "sylva/navigation/platform.hpp"
#include "sylva/navigation/route.hpp"
#include "sylva/sim/obstacles.hpp"

namespace sylva::navigation {

struct Footprint {
  double length = 1.5, width = 1.2;  // m, centred on the base
};

// Rigid discs in 1 m buckets; people are discs that move.
class CollisionJudge {
 public:
  CollisionJudge(std::vector<sim::ObstacleDisc> rigid, Footprint footprint);
  // The object the footprint touches (moving: the people at this step), if any.
  std::optional<sim::ObstacleDisc> contact(const PlatformState& s, const std::vector<sim::ObstacleDisc>& moving = {}) const;
  bool collides(const PlatformState& s, const std::vector<sim::ObstacleDisc>& moving = {}) const {
    return contact(s, moving).has_value();
  }
  const std::vector<sim::ObstacleDisc>& rigid() const { return rigid_; }

 private:
  bool touches(const PlatformState& s, const sim::ObstacleDisc& d) const;
  std::vector<sim::ObstacleDisc> rigid_;
  Footprint footprint_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> buckets_;
  double max_radius_ = 0.0;
};

struct InterventionConfig {
  double stuck_s = 10.0;       // s of autonomous driving without progress_m of route progress
  double progress_m = 0.5;
  double back_m = 2.0;         // the operator puts the robot back this far along its driven path
  double operator_speed = 0.4;  // m/s, reversing
};

struct Intervention {
  double t = 0.0;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  std::string kind;  // collision | stuck
  std::string object;  // collision: the class of what was hit
};

class InterventionLog {
 public:
  explicit InterventionLog(InterventionConfig config = {}) : config_(config) {}
  // Once per control step with the true state: a collision or no progress starts an intervention.
  void observe(double t, const PlatformState& truth, double progress, bool collision, const std::string& object = {});
  // While the operator drives: the command that replaces the robot's (reverse pure pursuit to the
  // point back_m back along the driven path); nothing once autonomy resumes.
  std::optional<VelocityCommand> operator_command(const PlatformState& truth, const PlatformLimits& limits);
  bool operator_active() const { return target_.has_value(); }
  const std::vector<Intervention>& events() const { return events_; }
  std::size_t collisions() const;
  std::size_t stuck() const;

 private:
  void start(double t, const PlatformState& truth, const std::string& kind, const std::string& object);
  InterventionConfig config_;
  std::vector<Eigen::Vector2d> driven_;  // the true path, a point every 0.1 m
  std::vector<Intervention> events_;
  std::optional<Eigen::Vector2d> target_;
  double best_progress_ = -1e9, best_t_ = 0.0;
};

}  // namespace sylva::navigation
