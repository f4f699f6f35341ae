#include "controller.hpp"

#include <cmath>

#include "sylva/grid/grid_map.hpp"
#include "sylva/navigation/navigate.hpp"

namespace sylva::navigation {

PlatformState planar(const SE3& T) {
  PlatformState s;
  s.x = T.translation().x(), s.y = T.translation().y();
  const Eigen::Vector3d f = T.rotation().col(0);
  s.yaw = std::atan2(f.y(), f.x());
  return s;
}

// The coarse route (a waypoint every 20 m, as a GNSS track gives it) in the odometry frame: the
// planar transform between the true and the estimated pose of the first posed frame.
void Controller::start(const pipeline::Frame& f) {
  const PlatformState truth = planar(sim_.start_pose()), est = planar(f.T_end);  // at rest since the start
  const double dyaw = est.yaw - truth.yaw, c = std::cos(dyaw), s = std::sin(dyaw);
  std::vector<Eigen::Vector2d> route;
  for (const Eigen::Vector2d& w : sim_.route().waypoints(20.0, sim_.route().length())) {
    const Eigen::Vector2d d = w - truth.xy();
    route.push_back(est.xy() + Eigen::Vector2d(c * d.x() - s * d.y(), s * d.x() + c * d.y()));
  }
  navigator_.emplace(config_, variant_, Route(std::move(route)));
}

void Controller::observe(const pipeline::Frame& f) {
  ++observed_;
  VelocityCommand command;
  if (f.posed) {
    if (!navigator_) start(f);
    estimate_.stamps.push_back(f.t_end);
    estimate_.poses.push_back(f.T_end);
    // At rest for the standstill (the odometry's IMU initialisation, as in every simulated sequence).
    if (f.t_end >= sim_.preset().trajectory.standstill_s)
      command = navigator_->update(f.t_end, planar(f.T_end), f.grid_window.get());
    if (navigator_->arrived()) stop_.store(true);
  }
  if (f.t_end >= time_limit_) timed_out_ = true, stop_.store(true);
  if (interrupt_ && interrupt_->load()) stop_.store(true);
  handshake_.issue(f.index + Handshake::kLatency, command);
}

}  // namespace sylva::navigation
