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

 private:
  struct Hit {  // one point of this step
    double x, y;
    float z, weight, variance;
    std::uint16_t label;  // kNumClasses: none
    std::uint16_t origin;  // index into origins_
  };
  struct LogOdds {  // ON §IV-E occupancy updates: L(p) of each evidence, the clamp, the binary threshold
    float hit, miss, free, soft, min, max, occupied;
  };
  // update() steps, in order.
  void bin_hits(double base_z);  // §IV-B lowest returns and the baseline elevation map
  void estimate_ground();        // §IV-B smoothed ground
  void count_sector_hits();      // §IV-C
  void carve();                  // free space from the beams
  void update_class_layers(std::size_t s, float* const* ground_class_log_odds,
                           float* const* obstacle_class_log_odds);  // §IV-D
  void update_obstacle(std::size_t s);                // §IV-E
  void clear_obstacle(std::size_t s, bool hit);
  void update_sky(std::size_t s);                     // §IV-E
  void reset_cell(std::size_t s);
  void merge_cell(std::size_t s);                     // §IV-F
  void touch(std::size_t s);  // marks a cell for this step's per-cell updates
  bool excluded_from_ground(std::uint16_t label) const {
    return label < kNumClasses && (is_obstacle_class_[label] || label == id(SemanticClass::Canopy));
  }

  GridConfig config_;
  double robot_height_;
  LogOdds log_odds_;
  GridMap map_;
  // Layer indices (layer:: names).
  int ground_min_, ground_min_all_, ground_floor_, ground_, ground_class_, obstacle_class_;
  int obstacle_log_odds_, sky_log_odds_, obstacle_, sky_, clearance_, obstacle_bottom_, obstacle_top_, provisional_;
  int elevation_, elevation_variance_, elevation_scan_, merged_, slope_elevation_, slope_merged_;
  std::vector<int> ground_class_layers_, obstacle_class_layers_;  // per class, §IV-D log-odds
  // Per class: obstacle class, traversable class (§IV-F), static obstacle (free space keeps its evidence).
  std::vector<bool> is_obstacle_class_, is_traversable_class_, is_static_obstacle_class_;
  // This step: points, and per-touched-cell accumulators (reset after each update).
  std::vector<Hit> hits_;
  std::vector<Eigen::Vector3d> origins_;  // sensor origin per integrate() call of this step
  std::vector<std::uint32_t> hit_slots_;  // per hit; kOutside if outside the window
  std::vector<float> ground_class_hits_, obstacle_class_hits_;  // n_c per cell and class (§IV-D), by sector
  std::vector<float> obstacle_weight_;      // obstacle evidence: obstacle-class weights, class-less geometry
  std::vector<float> soft_weight_;          // obstacle-sector weight of non-obstacle classes
  std::vector<float> unclassed_hits_;       // obstacle-sector returns of class 0 (outside the camera)
  std::vector<float> unclassed_high_hits_;  // those at least unknown_min_height above the ground
  std::vector<float> sky_hits_;
  std::vector<float> low_returns_;          // ground- and obstacle-sector returns
  std::vector<float> obstacle_low_z_, obstacle_high_z_;  // span of the obstacle-sector returns
  std::vector<float> band_crossings_;       // beams that crossed a cell within its obstacle band
  std::vector<std::uint8_t> is_touched_;
  std::vector<std::uint32_t> touched_cells_;
  std::uint64_t steps_ = 0;
};

}  // namespace sylva::grid
