#pragma once
// The vdb variant's map for the planner: after the map stage, on its thread and in frame order,
// every `every`-th frame projects the VDB map around the robot (vdb_projection) into
// Frame::grid_window, the slot through which the grid variants' layers reach the controller. The
// controller never touches the VDB map itself while the stages run.
#include "sylva/grid/grid_map.hpp"
#include "sylva/navigation/cost_grid.hpp"
#include "sylva/pipeline/map_stage.hpp"

namespace sylva::navigation {

class VdbProjectionStage : public pipeline::Stage {
 public:
  VdbProjectionStage(const pipeline::MapStage& map, const PlannerConfig& config, double robot_height, std::size_t every)
      : map_(map), config_(config), robot_height_(robot_height), every_(every) {}
  pipeline::StageId id() const override { return pipeline::StageId::Grid; }
  void process(pipeline::Frame& f) override {
    if (!f.posed || f.index % every_ != 0) return;
    const Eigen::Vector3d p = f.T_end.translation();
    f.grid_window = std::make_shared<const grid::GridMap>(
        vdb_projection(map_.map(), p.head<2>(), p.z() - 2.0, p.z() + robot_height_ + 0.5, robot_height_, config_));
  }

 private:
  const pipeline::MapStage& map_;
  PlannerConfig config_;
  double robot_height_;
  std::size_t every_;
};

}  // namespace sylva::navigation
