#pragma once
// The robot's side of `sylva navigate` (issue 23): it knows its odometry pose, the coarse route
// (waypoints every ~20 m, like a GNSS track, in its odometry frame) and its maps. Every
// replan_period_s it builds the cost grid of its map variant around itself and plans to the local
// goal goal_ahead_m along the route; every step pure pursuit follows the last path.
#include <vector>

#include "sylva/navigation/config.hpp"
#include "sylva/navigation/cost_grid.hpp"
#include "sylva/navigation/planner.hpp"
#include "sylva/navigation/route.hpp"

namespace sylva::navigation {

class Navigator {
 public:
  Navigator(PlannerConfig config, MapVariant variant, Route route);
  // `window`: the map's layers after this frame (the semantic grid's, or the VDB projection's);
  // null where this frame brought none (no replanning then).
  VelocityCommand update(double t, const PlatformState& pose, const grid::GridMap* window);
  bool arrived() const { return arrived_; }
  const std::vector<double>& planner_ms() const { return planner_ms_; }
  const Path& path() const { return path_; }
  std::size_t replans() const { return planner_ms_.size(); }
  std::size_t failed_plans() const { return failed_; }

 private:
  void replan(const PlatformState& pose, const grid::GridMap& window);
  PlannerConfig config_;
  MapVariant variant_;
  Route route_;
  Path path_;
  double last_plan_t_ = -1e9;
  bool arrived_ = false;
  std::vector<double> planner_ms_;
  std::size_t failed_ = 0;
};

}  // namespace sylva::navigation
