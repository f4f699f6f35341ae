#pragma once
// Every parameter of the local planner and the follower (issue 23), one struct with defaults. The
// same values plan on every map variant: only what the map provides differs.
#include "sylva/navigation/platform.hpp"

namespace sylva::navigation {

struct PlannerConfig {
  double resolution = 0.2;     // m per cost cell
  double window_m = 19.0;      // side of the robot-centred cost window (inside the grid's 20 m)
  // Geometry: a cell is lethal where its height differs from a neighbour's by more than max_step
  // (a wheel cannot climb it) or where the map's slope exceeds max_slope_deg.
  double max_step_m = 0.2;
  double max_slope_deg = 35.0;
  // VDB columns: non-traversable voxels from this high above the column's lowest voxel up to the
  // robot height block the cell (D4.4 §4.1 threshold 0.5).
  double vdb_min_height_m = 0.15;
  double vdb_traversable_p = 0.5;
  // Inflation: lethal within inflation_m of a lethal cell (half the footprint width and a margin),
  // then a cost falling from soft_cost to 0 over soft_m more.
  double inflation_m = 0.75;
  double soft_m = 1.0;
  double soft_cost = 4.0;
  double unknown_cost = 1.5;   // extra cost per cell of unobserved ground
  double escape_m = 1.0;       // lethal cells this close to the start may be left (cost escape_cost)
  double escape_cost = 60.0;
  // Route: the local goal is this far ahead along the coarse route (clipped to the window).
  double goal_ahead_m = 8.0;
  double replan_period_s = 0.5;  // >= 2 Hz
  // Pure pursuit.
  double lookahead_m = 1.5;
  double cruise_speed = 1.0;     // m/s
  double turn_in_place_rad = 1.0;  // heading error beyond which the robot turns on the spot
  double goal_tolerance_m = 1.0;
  PlatformLimits platform;

  template <class V>
  void visit(V& v) {
    v("resolution", resolution); v("window_m", window_m); v("max_step_m", max_step_m);
    v("max_slope_deg", max_slope_deg); v("vdb_min_height_m", vdb_min_height_m);
    v("vdb_traversable_p", vdb_traversable_p); v("inflation_m", inflation_m); v("soft_m", soft_m);
    v("soft_cost", soft_cost); v("unknown_cost", unknown_cost); v("escape_m", escape_m);
    v("escape_cost", escape_cost); v("goal_ahead_m", goal_ahead_m); v("replan_period_s", replan_period_s);
    v("lookahead_m", lookahead_m); v("cruise_speed", cruise_speed); v("turn_in_place_rad", turn_in_place_rad);
    v("goal_tolerance_m", goal_tolerance_m); v("platform", platform);
  }
};

}  // namespace sylva::navigation
