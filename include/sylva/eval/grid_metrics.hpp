#pragma once
// Grid metrics of Overcoming Nature §VI-B against ground truth on a fixed world raster: the
// rolling grid is recorded into the raster as it moves (each cell keeps its last state while it
// was in the window), then obstacle precision, obstacle recall and steep cells are counted.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sylva/grid/grid_map.hpp"

namespace sylva::eval {

struct Raster {
  double origin_x = 0, origin_y = 0, resolution = 0.1;  // world x, y of cell (0, 0)'s corner
  int rows = 0, cols = 0;                               // row = y, col = x
  std::size_t cells() const { return std::size_t(rows) * std::size_t(cols); }
  // Cell index of a world point; -1 outside.
  long index(double x, double y) const;
};

// Records the observed cells (known ground, layer "ground") of the listed layers of a rolling grid.
class GridRecorder {
 public:
  GridRecorder(const Raster& raster, std::vector<std::string> layers);
  void record(const grid::GridMap& window);
  const Raster& raster() const { return raster_; }
  const std::vector<float>& layer(const std::string& name) const;  // NaN where never observed
  const std::vector<std::uint8_t>& observed() const { return observed_; }

 private:
  Raster raster_;
  std::vector<std::string> names_;
  std::vector<std::vector<float>> values_;
  std::vector<std::uint8_t> observed_;
};

// Cells covered by the robot's footprint rectangle (length along the heading) at the poses
// (x, y, yaw).
std::vector<std::uint8_t> footprint_mask(const Raster& raster, const std::vector<Eigen::Vector3d>& xy_yaw,
                                         double length, double width);

struct GridMetrics {
  std::size_t observed_cells = 0, traversed_cells = 0;
  double detected_obstacle_m2 = 0, intersecting_obstacle_m2 = 0, traversed_m2 = 0;
  double false_obstacle_percent = 0;  // intersecting / detected x 100 (Table II)
  std::size_t true_obstacle_cells = 0, detected_true_obstacle_cells = 0;
  double obstacle_recall = 0;
  std::size_t steep_cells_standard = 0, steep_cells_merged = 0;  // traversed cells with slope > threshold
};

// obstacle: binary layer; slopes in rad; traversed / rigid truth masks on the same raster. Only
// observed cells count.
GridMetrics evaluate_grid(const Raster& raster, const std::vector<std::uint8_t>& observed,
                          const std::vector<float>& obstacle, const std::vector<float>& slope_standard,
                          const std::vector<float>& slope_merged, const std::vector<std::uint8_t>& traversed,
                          const std::vector<std::uint8_t>& rigid_truth, double slope_threshold_deg);

}  // namespace sylva::eval
