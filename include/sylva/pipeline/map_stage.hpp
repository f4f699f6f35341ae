#pragma once
// The occupancy + traversability VDB map (D4.4 §4): the cloud moved to the world with the scan-end
// pose, rays from the sensor origin, the scores fused as log-odds. Keeps the world points in the
// frame (Frame::world) for the grid and the evaluation. With map.window.radius the map's window
// follows the sensor (VdbMap::move_window); Frame::map_memory_mb is then the window's memory.
#include "sylva/map/vdb_map.hpp"
#include "sylva/pipeline/frame_source.hpp"
#include "sylva/pipeline/stage.hpp"

namespace sylva::pipeline {

class MapStage : public Stage {
 public:
  MapStage(const map::MapConfig& config, const SourceInfo& source);
  StageId id() const override { return StageId::Mapping; }
  void process(Frame& frame) override;
  std::size_t points() const { return points_; }  // processed so far
  const map::VdbMap& map() const { return map_; }
  map::VdbMap& map() { return map_; }

 private:
  std::size_t points_ = 0;
  map::VdbMap map_;
  SE3 T_base_lidar_;
  std::size_t integrated_ = 0;
};

// World points of the frame's cloud (T_end * T_base_lidar), as the map stage computes them.
std::vector<Eigen::Vector3d> world_points(const Frame& frame, const SE3& T_base_lidar);

}  // namespace sylva::pipeline
