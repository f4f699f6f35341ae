#include "sylva/pipeline/grid_stage.hpp"

#include <chrono>

#include "sylva/core/classes.hpp"
#include "sylva/core/error.hpp"
#include "sylva/learning/labels.hpp"
#include "sylva/pipeline/map_stage.hpp"

namespace sylva::pipeline {
namespace {

// The network's four classes as the sylva classes the grid's class layers know (D4.4 §3).
std::uint16_t sylva_class_of(std::uint8_t label4) {
  switch (label4) {
    case learning::kGround: return id(SemanticClass::Ground);
    case learning::kShrub: return id(SemanticClass::Shrub);
    case learning::kStem: return id(SemanticClass::Stem);
    case learning::kCanopy: return id(SemanticClass::Canopy);
    default: return id(SemanticClass::Unknown);
  }
}

// The frame's classes per cloud point for the grid, by semantic source.
void set_classes(const Frame& f, GridSemantics semantics, PointCloud& cloud) {
  switch (semantics) {
    case GridSemantics::Camera:
      cloud.label = f.camera_classes;
      cloud.add_extra("confidence").values.assign(f.camera_confidence.begin(), f.camera_confidence.end());
      break;
    case GridSemantics::Network:
      cloud.label.resize(f.label4.size());
      for (std::size_t i = 0; i < f.label4.size(); ++i) cloud.label[i] = sylva_class_of(f.label4[i]);
      break;
    case GridSemantics::Labels: cloud.label = f.cloud.label; break;
    case GridSemantics::Geometry: break;
  }
}

}  // namespace

const char* to_string(GridSemantics s) {
  switch (s) {
    case GridSemantics::Camera: return "camera";
    case GridSemantics::Network: return "network";
    case GridSemantics::Labels: return "labels";
    case GridSemantics::Geometry: return "geometry";
  }
  return "?";
}

GridStage::GridStage(const grid::GridConfig& config, double robot_height, GridSemantics semantics, const SourceInfo& source)
    : grid_(config, robot_height), semantics_(semantics), T_base_lidar_(source.T_base_lidar) {}

void GridStage::process(Frame& f) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!anchor_) anchor_ = (anchor_fn_ ? anchor_fn_(f) : std::nullopt).value_or(SE3());
  const SE3& A = *anchor_;
  PointCloud cloud;  // the semantic point cloud of ON §IV, grid world frame
  cloud.xyz = f.world.empty() ? world_points(f, T_base_lidar_) : f.world;
  for (Eigen::Vector3d& p : cloud.xyz) p = A * p;
  set_classes(f, semantics_, cloud);
  // A source labelled in part (SemanticKITTI: the first scans) feeds its other scans' geometry.
  if (semantics_ == GridSemantics::Labels) {
    if (f.cloud.has_label()) seen_labels_ = true;
    else if (!seen_labels_) throw Error("grid semantics from labels need per-point labels (a simulated sequence)");
  }
  const Eigen::Vector3d origin = f.world.empty() ? (f.T_end * T_base_lidar_).translation() : f.origin;
  grid_.integrate(cloud, A * origin);
  points_ += f.cloud.size();
  grid_.update((A * f.T_end).translation());
  f.ms[std::size_t(StageId::Grid)] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!snapshot_.empty()) f.grid_window = std::make_shared<const grid::GridMap>(grid_.map().with_layers(snapshot_));
}

}  // namespace sylva::pipeline
