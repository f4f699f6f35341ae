#include "sylva/navigation/navigator.hpp"

#include <chrono>
#include <cmath>

namespace sylva::navigation {

Navigator::Navigator(PlannerConfig config, MapVariant variant, Route route)
    : config_(config), variant_(variant), route_(std::move(route)) {}

void Navigator::replan(const PlatformState& pose, const grid::GridMap& window) {
  const auto t0 = std::chrono::steady_clock::now();
  const double s = route_.progress(pose.xy());
  const Eigen::Vector2d goal = route_.point(s + config_.goal_ahead_m);
  CostGrid g = cost_from_grid(window, variant_, pose.xy(), config_);
  inflate(g, config_);
  path_ = plan_path(g, pose.xy(), goal, config_);
  if (path_.points.size() < 2) ++failed_;
  planner_ms_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
}

VelocityCommand Navigator::update(double t, const PlatformState& pose, const grid::GridMap* window) {
  if (route_.points().empty()) return {};
  if ((pose.xy() - route_.points().back()).norm() < config_.goal_tolerance_m) arrived_ = true;
  if (arrived_) return {};
  if (window && t - last_plan_t_ >= config_.replan_period_s - 1e-9) replan(pose, *window), last_plan_t_ = t;
  return pursue(path_, pose, config_);
}

}  // namespace sylva::navigation
