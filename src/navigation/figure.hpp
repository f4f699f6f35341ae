#pragma once
// figures/navigation.png: the truth's map from above (rigid obstacles dark, shrubs green, grass
// light green), the route, the true driven path (blue; magenta while the operator drove), the
// odometry's path (orange), and every intervention (red ring: collision, yellow: stuck).
#include <string>

#include "sylva/io/trajectory.hpp"
#include "sylva/navigation/live_sim.hpp"

namespace sylva::navigation {

void write_navigation_figure(const std::string& path, const LiveSimulator& sim, const io::Trajectory& estimate,
                             const io::Trajectory& truth);

}  // namespace sylva::navigation
