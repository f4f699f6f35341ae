#include "grid_truth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "sylva/core/classes.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/image.hpp"
#include "sylva/viz/figures.hpp"

namespace sylva::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A float32 or uint8 2-D .npy (NumPy v1.0, C order) as floats; throws sylva::Error naming the file.
std::vector<float> read_npy_2d(const std::string& path, int rows, int cols) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot open", path);
  char magic[8];
  f.read(magic, 8);
  if (!f || std::memcmp(magic, "\x93NUMPY", 6) != 0) throw Error("not a .npy file", path);
  unsigned char len[2];
  f.read(reinterpret_cast<char*>(len), 2);
  std::string header(std::size_t(len[0] | (len[1] << 8)), '\0');
  f.read(header.data(), std::streamsize(header.size()));
  const bool f4 = header.find("'<f4'") != std::string::npos, u1 = header.find("'|u1'") != std::string::npos;
  if (!f || (!f4 && !u1) || header.find("'fortran_order': False") == std::string::npos)
    throw Error("unsupported .npy layout (float32 or uint8, C order)", path);
  const std::size_t n = std::size_t(rows) * std::size_t(cols);
  std::vector<float> out(n);
  if (f4) {
    f.read(reinterpret_cast<char*>(out.data()), std::streamsize(n * 4));
  } else {
    std::vector<std::uint8_t> b(n);
    f.read(reinterpret_cast<char*>(b.data()), std::streamsize(n));
    for (std::size_t i = 0; i < n; ++i) out[i] = b[i];
  }
  if (!f) throw Error("truncated .npy raster (expected " + std::to_string(rows) + "x" + std::to_string(cols) + ")", path);
  return out;
}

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

// The .npy and its figure (sylva_viz: colour map by layer kind, colour bar or legend, scale bar).
void write_layer_png(const fs::path& dir, const std::string& name, const std::vector<float>& v, int rows, int cols,
                     double resolution) {
  io::write_npy((dir / (name + ".npy")).string(), v, rows, cols);
  viz::Raster r{v, rows, cols, 0.0, 0.0, resolution};
  io::write_png((dir / (name + ".png")).string(), viz::layer_figure(name, r));
}

// ON Fig. 7 colours: traversed blue, detected obstacles red, their intersection purple, other
// observed cells grey; true rigid obstacles missed in yellow.
io::Image8 evaluation_image(const grid::Raster& r, const std::vector<std::uint8_t>& observed,
                            const std::vector<float>& obstacle, const std::vector<std::uint8_t>& traversed,
                            const std::vector<std::uint8_t>& rigid) {
  io::Image8 im{r.cols, r.rows, 3, std::vector<std::uint8_t>(r.cells() * 3, 0)};
  for (int row = 0; row < r.rows; ++row)
    for (int col = 0; col < r.cols; ++col) {
      const std::size_t k = std::size_t(row) * r.cols + col;
      std::uint8_t* px = &im.data[(std::size_t(r.rows - 1 - row) * r.cols + col) * 3];
      const bool o = obstacle[k] == 1.f;
      std::uint8_t rgb[3] = {0, 0, 0};
      if (observed[k]) rgb[0] = rgb[1] = rgb[2] = 90;
      if (traversed[k]) rgb[0] = 40, rgb[1] = 80, rgb[2] = 255;
      if (o) rgb[0] = 255, rgb[1] = 30, rgb[2] = 30;
      if (o && traversed[k]) rgb[0] = 200, rgb[1] = 40, rgb[2] = 255;
      if (rigid[k] && !o) rgb[0] = 255, rgb[1] = 230, rgb[2] = 0;
      std::memcpy(px, rgb, 3);
    }
  return im;
}

}  // namespace

void write_elevation_comparison(const std::string& dir, const std::vector<float>& elevation, const std::vector<float>& merged,
                                int rows, int cols, double resolution) {
  const viz::Raster e{elevation, rows, cols, 0.0, 0.0, resolution}, m{merged, rows, cols, 0.0, 0.0, resolution};
  io::write_png((fs::path(dir) / "elevation_vs_merged.png").string(), viz::elevation_comparison_figure(e, m));
}

void write_layer(const std::string& dir, const std::string& name, const std::vector<float>& v, int rows, int cols,
                 double resolution) {
  write_layer_png(fs::path(dir), name, v, rows, cols, resolution);
}

std::unique_ptr<GridTruth> GridTruth::open(const std::string& dir, const io::SequenceMeta& meta,
                                           const std::optional<io::Trajectory>& gt, const grid::GridConfig& config,
                                           double robot_height) {
  const fs::path gt_dir = fs::path(dir) / "gt";
  const bool have_truth = gt && fs::exists(gt_dir / "elevation.npy") && fs::exists(gt_dir / "traversable.npy") &&
                          fs::exists(gt_dir / "footprint.csv") && meta.raster.rows > 0 && meta.raster.cols > 0;
  if (!have_truth) return nullptr;
  return std::unique_ptr<GridTruth>(new GridTruth(gt_dir.string(), meta, config, robot_height));
}

GridTruth::GridTruth(const std::string& gt_dir, const io::SequenceMeta& meta, const grid::GridConfig& config,
                     double robot_height)
    : gt_dir_(gt_dir),
      meta_(meta),
      config_(config),
      robot_height_(robot_height),
      raster_{meta.raster.origin_x, meta.raster.origin_y, meta.raster.resolution, meta.raster.rows, meta.raster.cols},
      recorded_{grid::layer::kObstacle,       grid::layer::kSky,         grid::layer::kElevation,
                grid::layer::kMerged,         grid::layer::kGround,      grid::layer::kSlopeElevation,
                grid::layer::kSlopeMerged,    grid::layer::kGroundClass, grid::layer::kObstacleClass},
      recorder_(raster_, recorded_),
      rigid_(raster_.cells(), 0) {
  elevation_ = read_npy_2d((fs::path(gt_dir) / "elevation.npy").string(), raster_.rows, raster_.cols);
  traversable_ = read_npy_2d((fs::path(gt_dir) / "traversable.npy").string(), raster_.rows, raster_.cols);
}

void GridTruth::add(const grid::SemanticGrid& grid, const map::WorldScan& truth) {
  recorder_.record(grid);
  auto rigid_class = [](std::uint16_t l) {
    return l == id(SemanticClass::Stem) || l == id(SemanticClass::Rock) || l == id(SemanticClass::Deadwood);
  };
  for (std::size_t i = 0; i < truth.labels.size(); ++i) {
    if (!rigid_class(truth.labels[i])) continue;
    const Eigen::Vector3d& p = truth.points[i];
    if ((p - truth.origin).norm() > config_.max_range) continue;
    // A point outside the robot-centred window never reached the grid: not a cell it could detect.
    if (!grid.map().contains(grid.map().lattice(p.head<2>()))) continue;
    const long c = raster_.index(p.x(), p.y());
    if (c < 0 || traversable_[std::size_t(c)] != 0.f) continue;
    const double h = p.z() - elevation_[std::size_t(c)];
    if (h > 0.0 && h < robot_height_) rigid_[std::size_t(c)] = 1;
  }
}

json GridTruth::finish(const std::string& out_dir, double t_first, double t_last) const {
  const fs::path map_dir = fs::path(out_dir) / "map";
  std::error_code ec;
  fs::create_directories(map_dir, ec);
  if (ec) throw Error("cannot create output directory: " + ec.message(), map_dir.string());
  const grid::Raster& raster = raster_;
  const grid::GridRecorder* recorder = &recorder_;
  const std::vector<std::uint8_t>& rigid_truth = rigid_;
  const grid::GridConfig& config = config_;
  for (const std::string& name : recorded_)
    write_layer_png(map_dir, name, recorder->layer(name), raster.rows, raster.cols, raster.resolution);
  write_elevation_comparison(map_dir, recorder->layer(grid::layer::kElevation), recorder->layer(grid::layer::kMerged),
                             raster.rows, raster.cols, raster.resolution);
  const std::vector<std::uint8_t> traversed =
      grid::footprint_mask(raster, read_footprint((fs::path(gt_dir_) / "footprint.csv").string(), t_first, t_last),
                           meta_.footprint_length_m, meta_.footprint_width_m);
  const grid::GridMetrics g = grid::evaluate_grid(
      raster, recorder->observed(), recorder->layer(grid::layer::kObstacle), recorder->layer(grid::layer::kSlopeElevation),
      recorder->layer(grid::layer::kSlopeMerged), traversed, rigid_truth, config.slope_threshold_deg);
  std::vector<float> truth_f(rigid_truth.begin(), rigid_truth.end()), traversed_f(traversed.begin(), traversed.end());
  io::write_npy((map_dir / "true_obstacle.npy").string(), truth_f, raster.rows, raster.cols);
  io::write_npy((map_dir / "traversed.npy").string(), traversed_f, raster.rows, raster.cols);
  io::write_png((map_dir / "evaluation.png").string(),
                evaluation_image(raster, recorder->observed(), recorder->layer(grid::layer::kObstacle), traversed, rigid_truth));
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
                         {"slope_threshold_deg", config.slope_threshold_deg}};
}

}  // namespace sylva::app
