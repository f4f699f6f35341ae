#pragma once
// `sylva navigate` (issue 23): the simulator runs live, driven by the robot's commands; sylva's own
// pipeline (the runner of `sylva run`, the stages the chosen map needs) maps from the simulated
// LiDAR and IMU at the true pose each step; the robot plans on that map and follows its path; the
// truth counts collisions, stuck and interventions. Writes report.json (navigation block),
// trajectory.tum (odometry), truth.tum, figures/navigation.png and report.html into `out`.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "sylva/core/lie.hpp"
#include "sylva/navigation/config.hpp"
#include "sylva/navigation/cost_grid.hpp"
#include "sylva/navigation/judge.hpp"
#include "sylva/pipeline/system_config.hpp"

namespace sylva::navigation {

struct NavigateRequest {
  std::string preset = "ugv-trail";
  std::uint64_t seed = 1;
  std::string out;
  MapVariant map = MapVariant::Merged;
  double distance = 200.0;   // m along the trail
  double time_limit_s = 0.0;  // simulated; 0: 60 s + 3 x distance / cruise speed
  std::string model;          // the network (merged, vdb); default models/traversability.pt
  pipeline::SystemConfig config;
  PlannerConfig planner;
  InterventionConfig interventions;
};

struct NavigateCallbacks {
  std::function<void(const std::string&)> warning = [](const std::string&) {};
  const std::atomic<bool>* stop = nullptr;  // SIGINT: end the run with what was driven
};

// Throws sylva::Error for bad options; the run itself never throws for what the robot does.
nlohmann::json run_navigation(const NavigateRequest& request, const NavigateCallbacks& callbacks = {});

// The robot's odometry pose as the planner's planar state (x, y, heading of the base x axis).
PlatformState planar(const SE3& T);

}  // namespace sylva::navigation
