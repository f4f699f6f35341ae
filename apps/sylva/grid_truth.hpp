#pragma once
// The grid metrics of Overcoming Nature §VI-B against the simulator's truth, shared by `sylva grid`
// and `sylva run`: records the grid's layers into the sequence's raster after each update, collects
// the true rigid obstacles, and at the end writes DIR/map/ and the metric keys of report["grid"].
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sylva/grid/config.hpp"
#include "sylva/grid/evaluation.hpp"
#include "sylva/grid/semantic_grid.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/map/scan_input.hpp"

namespace sylva::app {

// A grid layer as DIR/NAME.npy and its figure DIR/NAME.png (viz::layer_figure; resolution: m per cell).
void write_layer(const std::string& dir, const std::string& name, const std::vector<float>& v, int rows, int cols,
                 double resolution);
// DIR/elevation_vs_merged.png: the baseline elevation map beside the merged one, one colour range.
void write_elevation_comparison(const std::string& dir, const std::vector<float>& elevation, const std::vector<float>& merged,
                                int rows, int cols, double resolution);

class GridTruth {
 public:
  // nullptr without the simulator's trajectory (gt), rasters and footprint.
  static std::unique_ptr<GridTruth> open(const std::string& sequence_dir, const io::SequenceMeta& meta,
                                         const std::optional<io::Trajectory>& gt, const grid::GridConfig& config,
                                         double robot_height);
  // After each grid update: records the layers; truth_scan is the scan moved with the ground-truth
  // poses (labelled points of rigid classes within robot height above the bare earth, in cells the
  // simulator's raster marks non-traversable, are true obstacles).
  void add(const grid::SemanticGrid& grid, const map::WorldScan& truth_scan);
  // Writes out_dir/map/ and returns the metric keys for report["grid"]; t_first, t_last: the span of
  // the processed scans (the footprint traversed).
  nlohmann::json finish(const std::string& out_dir, double t_first, double t_last) const;

 private:
  GridTruth(const std::string& gt_dir, const io::SequenceMeta& meta, const grid::GridConfig& config, double robot_height);
  std::string gt_dir_;
  io::SequenceMeta meta_;
  grid::GridConfig config_;
  double robot_height_;
  grid::Raster raster_;
  std::vector<float> elevation_, traversable_;
  std::vector<std::string> recorded_;
  grid::GridRecorder recorder_;
  std::vector<std::uint8_t> rigid_;
};

}  // namespace sylva::app
