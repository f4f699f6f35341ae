#include "sylva/eval/grid_truth.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "sylva/core/classes.hpp"
#include "sylva/core/error.hpp"
#include "sylva/grid/semantic_grid.hpp"
#include "sylva/io/image.hpp"

namespace sylva::eval {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// gt/footprint.csv: t,x,y,z,yaw -> (x, y, yaw) for t in [t0, t1].
std::vector<Eigen::Vector3d> read_footprint(const std::string& path, double t0, double t1) {
  std::ifstream f(path);
  if (!f) throw Error("cannot open", path);
  std::string line;
  std::getline(f, line);
  std::vector<Eigen::Vector3d> out;
  while (std::getline(f, line)) {
    double t, x, y, z, yaw;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf", &t, &x, &y, &z, &yaw) != 5) throw Error("bad footprint line", path);
    if (t >= t0 - 1e-6 && t <= t1 + 1e-6) out.emplace_back(x, y, yaw);
  }
  return out;
}

bool rigid_class(std::uint16_t l) {
  return l == id(SemanticClass::Stem) || l == id(SemanticClass::Rock) || l == id(SemanticClass::Deadwood);
}

}  // namespace

const std::vector<std::string>& GridTruth::recorded_layers() {
  static const std::vector<std::string> names = {
      grid::layer::kObstacle, grid::layer::kSky,           grid::layer::kElevation,
      grid::layer::kMerged,   grid::layer::kGround,        grid::layer::kSlopeElevation,
      grid::layer::kSlopeMerged, grid::layer::kGroundClass, grid::layer::kObstacleClass};
  return names;
}

std::unique_ptr<GridTruth> GridTruth::open(const std::string& gt_dir, const io::SequenceMeta& meta,
                                           const grid::GridConfig& config, double robot_height) {
  const fs::path d(gt_dir);
  const bool have_truth = fs::exists(d / "elevation.npy") && fs::exists(d / "traversable.npy") &&
                          fs::exists(d / "footprint.csv") && meta.raster.rows > 0 && meta.raster.cols > 0;
  if (!have_truth) return nullptr;
  return std::unique_ptr<GridTruth>(new GridTruth(gt_dir, meta, config, robot_height));
}

GridTruth::GridTruth(const std::string& gt_dir, const io::SequenceMeta& meta, const grid::GridConfig& config,
                     double robot_height)
    : gt_dir_(gt_dir),
      meta_(meta),
      config_(config),
      robot_height_(robot_height),
      raster_{meta.raster.origin_x, meta.raster.origin_y, meta.raster.resolution, meta.raster.rows, meta.raster.cols},
      recorder_(raster_, recorded_layers()),
      rigid_(raster_.cells(), 0) {
  elevation_ = io::read_npy((fs::path(gt_dir) / "elevation.npy").string(), raster_.rows, raster_.cols);
  traversable_ = io::read_npy((fs::path(gt_dir) / "traversable.npy").string(), raster_.rows, raster_.cols);
}

void GridTruth::record(const grid::GridMap& window) { recorder_.record(window); }

void GridTruth::add_truth(const std::vector<Eigen::Vector3d>& points, const std::vector<std::uint16_t>& labels,
                          const Eigen::Vector3d& origin, const grid::GridMap& window) {
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (!rigid_class(labels[i])) continue;
    const Eigen::Vector3d& p = points[i];
    if ((p - origin).norm() > config_.max_range) continue;
    // A point outside the robot-centred window never reached the grid: not a cell it could detect.
    if (!window.contains(window.lattice(p.head<2>()))) continue;
    const long c = raster_.index(p.x(), p.y());
    if (c < 0 || traversable_[std::size_t(c)] != 0.f) continue;
    const double h = p.z() - elevation_[std::size_t(c)];
    if (h > 0.0 && h < robot_height_) rigid_[std::size_t(c)] = 1;
  }
}

GridTruthResult GridTruth::finish(double t_first, double t_last) const {
  GridTruthResult r;
  r.raster = raster_;
  r.layer_names = recorded_layers();
  for (const std::string& name : r.layer_names) r.layers.push_back(recorder_.layer(name));
  r.observed = recorder_.observed();
  r.rigid = rigid_;
  r.traversed = footprint_mask(raster_, read_footprint((fs::path(gt_dir_) / "footprint.csv").string(), t_first, t_last),
                               meta_.footprint_length_m, meta_.footprint_width_m);
  r.slope_threshold_deg = config_.slope_threshold_deg;
  r.metrics = evaluate_grid(raster_, r.observed, r.layer(grid::layer::kObstacle), r.layer(grid::layer::kSlopeElevation),
                            r.layer(grid::layer::kSlopeMerged), r.traversed, r.rigid, config_.slope_threshold_deg);
  return r;
}

const std::vector<float>& GridTruthResult::layer(const std::string& name) const {
  for (std::size_t i = 0; i < layer_names.size(); ++i)
    if (layer_names[i] == name) return layers[i];
  throw Error("layer not recorded", name);
}

json GridTruthResult::report() const {
  const GridMetrics& g = metrics;
  return {{"false_obstacle_percent", g.false_obstacle_percent},
          {"obstacle_recall", g.obstacle_recall},
          {"steep_cells_standard", g.steep_cells_standard},
          {"steep_cells_merged", g.steep_cells_merged},
          {"detected_obstacle_m2", g.detected_obstacle_m2},
          {"intersecting_obstacle_m2", g.intersecting_obstacle_m2},
          {"traversed_m2", g.traversed_m2},
          {"observed_m2", double(g.observed_cells) * raster.resolution * raster.resolution},
          {"true_obstacle_cells", g.true_obstacle_cells},
          {"detected_true_obstacle_cells", g.detected_true_obstacle_cells},
          {"slope_threshold_deg", slope_threshold_deg}};
}

}  // namespace sylva::eval
