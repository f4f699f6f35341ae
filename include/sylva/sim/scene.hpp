#pragma once
// The Embree 3 scene of a World. Embree stays out of this header.
#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "sylva/sim/world.hpp"

namespace sylva::sim {

struct Hit {
  bool hit = false;
  double range = 0.0;           // along the unit direction
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit, facing the ray origin
  std::uint16_t label = 0;      // SemanticClass id
};

class Scene {
 public:
  explicit Scene(const World& world);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  // Moves dynamic objects (people) to time t. Not thread-safe against intersect().
  void set_time(double t);
  // Thread-safe. `direction` must be unit length.
  Hit intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) const;

  const World& world() const { return world_; }

 private:
  struct Impl;
  const World& world_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sylva::sim
