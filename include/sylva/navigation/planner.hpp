#pragma once
// Local planner and path follower (issue 23): A* over the inflated cost grid (8-connected, cost =
// step length x cell cost, Euclidean heuristic), to the local goal or, where that cannot be reached,
// to the reachable cell nearest to it (the robot then stops before what blocks it); pure pursuit
// along the path.
#include <vector>

#include <Eigen/Core>

#include "sylva/navigation/config.hpp"
#include "sylva/navigation/cost_grid.hpp"
#include "sylva/navigation/platform.hpp"

namespace sylva::navigation {

struct Path {
  std::vector<Eigen::Vector2d> points;  // cell centres from the start to the end
  bool reaches_goal = false;            // false: ends at the reachable cell nearest to the goal
  double cost = 0.0;
};

// `g` must be inflated. The start may lie in a lethal cell: lethal cells within escape_m of it
// cost escape_cost (the robot can back out of what it stands in), elsewhere they are never entered.
Path plan_path(const CostGrid& g, const Eigen::Vector2d& start, const Eigen::Vector2d& goal, const PlannerConfig& c);

// Pure pursuit (Coulter 1992): the point lookahead_m along the path from its nearest point, the arc
// through it; turns on the spot when it lies far off the heading; slows down to stop at the path's end.
VelocityCommand pursue(const Path& path, const PlatformState& pose, const PlannerConfig& c);

}  // namespace sylva::navigation
