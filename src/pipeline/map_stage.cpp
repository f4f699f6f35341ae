#include "sylva/pipeline/map_stage.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "sylva/map/traversability.hpp"

namespace sylva::pipeline {

MapStage::MapStage(const map::MapConfig& config, const SourceInfo& source)
    : map_(config), T_base_lidar_(source.T_base_lidar) {}

std::vector<Eigen::Vector3d> world_points(const Frame& f, const SE3& T_base_lidar) {
  const SE3 T_world_lidar = f.T_end * T_base_lidar;
  std::vector<Eigen::Vector3d> world(f.cloud.size());
  for (std::size_t i = 0; i < world.size(); ++i) world[i] = T_world_lidar * f.cloud.xyz[i];
  return world;
}

void MapStage::process(Frame& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f.world = world_points(f, T_base_lidar_);
  f.origin = (f.T_end * T_base_lidar_).translation();
  // Bounded memory (issue 22): tiles beyond map.window.radius go to disk first (no-op when off).
  map_.move_window(f.origin);
  // D4.4 eq. (17): each score fused as the logit of its clamped value; NaN: no score, not fused.
  map_.integrate(f.world, f.origin, map::score_logits(f.scores, map_.config().score_clamp));
  points_ += f.cloud.size();
  if (++integrated_ % 1000 == 0) f.map_memory_mb = map_.memory_mb();
  f.ms[std::size_t(StageId::Mapping)] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace sylva::pipeline
