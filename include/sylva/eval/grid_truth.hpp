#pragma once
// The grid metrics of Overcoming Nature §VI-B against the simulator's truth: records the rolling
// grid's layers into the sequence's world raster as the window moves, collects the true rigid
// obstacles the grid could have seen, and at the end counts false obstacles on the traversed path,
// obstacle recall and steep cells (eval/grid_metrics.hpp).
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "sylva/eval/grid_metrics.hpp"
#include "sylva/grid/config.hpp"
#include "sylva/grid/grid_map.hpp"
#include "sylva/io/sequence.hpp"

namespace sylva::eval {

// What finish() found: the recorded layers on the world raster, the truth masks and the metrics.
struct GridTruthResult {
  Raster raster;
  std::vector<std::string> layer_names;       // recorded layers, in recording order
  std::vector<std::vector<float>> layers;     // per name, NaN where never observed
  std::vector<std::uint8_t> observed, traversed, rigid;
  GridMetrics metrics;
  double slope_threshold_deg = 45.0;
  const std::vector<float>& layer(const std::string& name) const;
  nlohmann::json report() const;  // the metric keys of report["grid"]
};

class GridTruth {
 public:
  // The layers the recorder keeps (a grid window snapshot needs only these).
  static const std::vector<std::string>& recorded_layers();
  // nullptr unless gt_dir holds elevation.npy, traversable.npy and footprint.csv and the meta has a raster.
  static std::unique_ptr<GridTruth> open(const std::string& gt_dir, const io::SequenceMeta& meta,
                                         const grid::GridConfig& config, double robot_height);
  // After each grid update: the window as it is then (at least the recorded layers).
  void record(const grid::GridMap& window);
  // The scan moved with the ground-truth poses (world points, class per point, sensor origin):
  // points of rigid classes within robot height above the bare earth, in cells the raster marks
  // non-traversable and inside the window, are true obstacles.
  void add_truth(const std::vector<Eigen::Vector3d>& points, const std::vector<std::uint16_t>& labels,
                 const Eigen::Vector3d& origin, const grid::GridMap& window);
  // t_first, t_last: the span of the processed scans (the footprint traversed).
  GridTruthResult finish(double t_first, double t_last) const;

 private:
  GridTruth(const std::string& gt_dir, const io::SequenceMeta& meta, const grid::GridConfig& config, double robot_height);
  std::string gt_dir_;
  io::SequenceMeta meta_;
  grid::GridConfig config_;
  double robot_height_;
  Raster raster_;
  std::vector<float> elevation_, traversable_;
  GridRecorder recorder_;
  std::vector<std::uint8_t> rigid_;
};

}  // namespace sylva::eval
