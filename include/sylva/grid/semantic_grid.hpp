#pragma once
// The semantic grid mapper of Overcoming Nature §IV-B..F: semantic point clouds from any number
// of LiDARs -> ground elevation, sectors, semantic log-odds layers, obstacle and sky layers,
// the conventional elevation map (baseline) and the merged map, on one rolling GridMap.
//
//   SemanticGrid grid(config);
//   for each step: grid.integrate(cloud_world, sensor_origin) (per LiDAR); grid.update(base_position);
//
// A semantic cloud is a PointCloud in the world frame with `label` (sylva class ids) and an
// optional "confidence" extra (0..1, weights the class hits). Points of class 0 (unknown: outside
// the camera) add no class hit; in the obstacle sector they count as obstacle hits where the cell's
// accumulated class is an obstacle class. A cloud without labels feeds only the geometry, and every
// obstacle-sector return counts as an obstacle hit.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/point_cloud.hpp"
#include "sylva/grid/config.hpp"
#include "sylva/grid/grid_map.hpp"

namespace sylva::grid {

// Layer names (all float32; NaN = unknown).
namespace layer {
inline constexpr const char* kGroundMin = "ground_min";        // ON §IV-B min-height rule (no rigid-class points)
inline constexpr const char* kGroundMinAll = "ground_min_all";  // min-height rule over every point
inline constexpr const char* kGround = "ground";               // smoothed ground elevation
inline constexpr const char* kGroundClass = "ground_class";    // argmax class, ground sector (§IV-D)
inline constexpr const char* kObstacleClass = "obstacle_class";  // argmax class, obstacle sector
inline constexpr const char* kObstacleLogOdds = "obstacle_log_odds";  // §IV-E
inline constexpr const char* kSkyLogOdds = "sky_log_odds";
inline constexpr const char* kObstacle = "obstacle";  // binary 0/1
inline constexpr const char* kSky = "sky";            // binary 0/1
inline constexpr const char* kObstacleBottom = "obstacle_bottom";  // lowest obstacle-sector return since last free (world z)
inline constexpr const char* kObstacleTop = "obstacle_top";        // highest one
inline constexpr const char* kObstacleProvisional = "obstacle_provisional";  // 1: its hits were all class-less
inline constexpr const char* kClearance = "clearance";  // 1: beams crossed that band with no obstacle return (gone); 0: hit since
inline constexpr const char* kElevation = "elevation";  // baseline elevation map
inline constexpr const char* kElevationVariance = "elevation_variance";
inline constexpr const char* kMerged = "merged";  // §IV-F
inline constexpr const char* kSlopeElevation = "slope_elevation";  // rad
inline constexpr const char* kSlopeMerged = "slope_merged";
}  // namespace layer

class SemanticGrid {
 public:
  // robot_height > 0 overrides config.robot_height (the sequence's platform height).
  explicit SemanticGrid(const GridConfig& config, double robot_height = 0.0);

  // Adds one sensor's semantic cloud (world frame) observed from `sensor_origin` to this step.
  void integrate(const PointCloud& cloud, const Eigen::Vector3d& sensor_origin);
  // Moves the window to the base, then runs every layer update on the step's points.
  void update(const Eigen::Vector3d& base_position);

  const GridMap& map() const { return map_; }
  GridMap& map() { return map_; }
  const GridConfig& config() const { return config_; }
  double robot_height() const { return robot_height_; }
  std::uint64_t steps() const { return steps_; }
  // Per-class log-odds layer of the ground (false) or obstacle (true) sector.
  int class_layer(bool obstacle_sector, int class_id) const {
    return (obstacle_sector ? obstacle_class_layers_ : ground_class_layers_)[std::size_t(class_id)];
  }
  bool is_obstacle_class(int c) const { return c >= 0 && c < kNumClasses && obstacle_class_[std::size_t(c)]; }
  bool is_traversable_class(int c) const { return c >= 0 && c < kNumClasses && traversable_class_[std::size_t(c)]; }

 private:
  struct Hit {  // one point of this step
    double x, y;
    float z, weight, variance;
    std::uint16_t label;  // kNumClasses: none
    std::uint16_t origin;  // index into origins_
  };
  void carve(const std::vector<float>& ground);
  void merge_cell(std::size_t s);
  bool excluded_from_ground(std::uint16_t label) const {
    return label < kNumClasses && (obstacle_class_[label] || label == id(SemanticClass::Canopy));
  }

  GridConfig config_;
  double robot_height_;
  GridMap map_;
  int ground_min_, ground_min_all_, ground_floor_, ground_, ground_class_, obstacle_class_l_, obstacle_lo_, sky_lo_, obstacle_, sky_, clearance_, obstacle_bottom_, obstacle_top_, provisional_, elevation_,
      elevation_var_, elevation_scan_, merged_, slope_elevation_, slope_merged_;
  std::vector<int> ground_class_layers_, obstacle_class_layers_;
  std::vector<bool> obstacle_class_, traversable_class_, protected_class_;
  // This step: points, and per-touched-cell accumulators (reset after each update).
  std::vector<Hit> hits_;
  std::vector<Eigen::Vector3d> origins_;  // sensor origin per integrate() call of this step
  std::vector<float> passes_;             // beams that crossed a cell within its obstacle band, this step
  std::vector<std::uint32_t> slots_;  // per hit; kOutside if outside the window
  double base_z_ = 0.0;
  std::vector<float> counts_ground_, counts_obstacle_, obstacle_weight_, soft_weight_, unknown_obstacle_, unknown_high_, sky_hits_, low_returns_, low_z_, high_z_;
  std::vector<std::uint8_t> touched_flag_;
  std::vector<std::uint32_t> touched_;
  std::uint64_t steps_ = 0;
};

}  // namespace sylva::grid
