#pragma once
// The world's objects a robot of a given height cannot drive through, as discs on the ground plane:
// the truth behind the traversable raster of `sylva simulate` (gt/traversable.npy) and the collision
// judge of `sylva navigate` (issue 23). Cones (stems, logs, low branches) are sampled along their
// axis where they are below robot height; rock meshes become the disc of their bounding box.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sylva/sim/world.hpp"

namespace sylva::sim {

struct ObstacleDisc {
  Eigen::Vector2d center;
  double radius = 0.0;
  std::uint16_t label = 0;  // SemanticClass id
};

// Stems, deadwood and rocks (rigid), and with `shrubs` the shrubs, within robot_height of the ground.
std::vector<ObstacleDisc> low_obstacles(const World& world, double robot_height, bool shrubs);

}  // namespace sylva::sim
