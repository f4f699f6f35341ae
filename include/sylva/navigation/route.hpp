#pragma once
// A polyline route in the plane (the trail centre line, or the coarse GNSS-like waypoints the robot
// is given): arc length, the point at an arc length, and the progress of a position (arc length of
// its nearest point on the line).
#include <vector>

#include <Eigen/Core>

namespace sylva::navigation {

class Route {
 public:
  Route() = default;
  explicit Route(std::vector<Eigen::Vector2d> points);
  double length() const { return s_.empty() ? 0.0 : s_.back(); }
  Eigen::Vector2d point(double s) const;  // clamped to [0, length]
  double progress(const Eigen::Vector2d& xy) const;
  const std::vector<Eigen::Vector2d>& points() const { return p_; }
  // Waypoints every `spacing` m from the start to arc length `until` (both ends included).
  std::vector<Eigen::Vector2d> waypoints(double spacing, double until) const;

 private:
  std::vector<Eigen::Vector2d> p_;
  std::vector<double> s_;
};

}  // namespace sylva::navigation
