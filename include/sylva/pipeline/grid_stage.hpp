#pragma once
// The semantic-geometric grid of Overcoming Nature §IV-B..F on the frame's world points, with the
// classes of one semantic source: camera fusion (Fig. 4), the network, the simulator's labels, or
// none (geometry only).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sylva/grid/semantic_grid.hpp"
#include "sylva/pipeline/frame_source.hpp"
#include "sylva/pipeline/stage.hpp"

namespace sylva::pipeline {

enum class GridSemantics { Camera, Network, Labels, Geometry };
const char* to_string(GridSemantics s);

class GridStage : public Stage {
 public:
  GridStage(const grid::GridConfig& config, double robot_height, GridSemantics semantics, const SourceInfo& source);
  StageId id() const override { return StageId::Grid; }
  void process(Frame& frame) override;
  std::size_t points() const { return points_; }  // processed so far
  const grid::SemanticGrid& grid() const { return grid_; }
  GridSemantics semantics() const { return semantics_; }

  // The grid's world frame: `anchor(first frame)` (identity when it returns nothing), fixed from the
  // first frame on. Evaluation anchors estimated poses to the simulator's frame this way.
  void set_anchor(std::function<std::optional<SE3>(const Frame&)> anchor) { anchor_fn_ = std::move(anchor); }
  // After each update, Frame::grid_window holds a copy of these layers of the window.
  void snapshot_layers(std::vector<std::string> names) { snapshot_ = std::move(names); }

 private:
  std::size_t points_ = 0;
  grid::SemanticGrid grid_;
  GridSemantics semantics_;
  SE3 T_base_lidar_;
  std::function<std::optional<SE3>(const Frame&)> anchor_fn_;
  std::optional<SE3> anchor_;
  std::vector<std::string> snapshot_;
  bool seen_labels_ = false;
};

}  // namespace sylva::pipeline
