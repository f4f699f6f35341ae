#include "outputs.hpp"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/image.hpp"
#include "sylva/io/ply.hpp"
#include "sylva/pipeline/topdown.hpp"
#include "sylva/ros/result_bag.hpp"
#include "sylva/viz/figures.hpp"

namespace sylva::pipeline {
namespace fs = std::filesystem;

namespace {

void make_dir(const fs::path& d) {
  std::error_code ec;
  fs::create_directories(d, ec);
  if (ec) throw Error("cannot create output directory: " + ec.message(), d.string());
}

std::string frame_name(std::size_t k, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu%s", k, ext);
  return name;
}

// A grid layer as DIR/NAME.npy and its figure DIR/NAME.png (colour map by layer kind, scale bar).
void write_layer(const fs::path& dir, const std::string& name, const std::vector<float>& v, int rows, int cols,
                 double resolution) {
  io::write_npy((dir / (name + ".npy")).string(), v, rows, cols);
  io::write_png((dir / (name + ".png")).string(), viz::layer_figure(name, viz::Raster{v, rows, cols, 0.0, 0.0, resolution}));
}

// The baseline elevation map beside the merged one, one colour range.
void write_elevation_comparison(const fs::path& dir, const std::vector<float>& elevation, const std::vector<float>& merged,
                                int rows, int cols, double resolution) {
  const viz::Raster e{elevation, rows, cols, 0.0, 0.0, resolution}, m{merged, rows, cols, 0.0, 0.0, resolution};
  io::write_png((dir / "elevation_vs_merged.png").string(), viz::elevation_comparison_figure(e, m));
}

// ON Fig. 7 colours: traversed blue, detected obstacles red, their intersection purple, other
// observed cells grey; true rigid obstacles missed in yellow.
io::Image8 evaluation_image(const eval::GridTruthResult& t) {
  const eval::Raster& r = t.raster;
  const std::vector<float>& obstacle = t.layer(grid::layer::kObstacle);
  io::Image8 im{r.cols, r.rows, 3, std::vector<std::uint8_t>(r.cells() * 3, 0)};
  for (int row = 0; row < r.rows; ++row)
    for (int col = 0; col < r.cols; ++col) {
      const std::size_t k = std::size_t(row) * r.cols + col;
      std::uint8_t* px = &im.data[(std::size_t(r.rows - 1 - row) * r.cols + col) * 3];
      const bool o = obstacle[k] == 1.f;
      std::uint8_t rgb[3] = {0, 0, 0};
      if (t.observed[k]) rgb[0] = rgb[1] = rgb[2] = 90;
      if (t.traversed[k]) rgb[0] = 40, rgb[1] = 80, rgb[2] = 255;
      if (o) rgb[0] = 255, rgb[1] = 30, rgb[2] = 30;
      if (o && t.traversed[k]) rgb[0] = 200, rgb[1] = 40, rgb[2] = 255;
      if (t.rigid[k] && !o) rgb[0] = 255, rgb[1] = 230, rgb[2] = 0;
      std::memcpy(px, rgb, 3);
    }
  return im;
}

}  // namespace

void write_trajectory(const std::string& out, const io::Trajectory& est, bool kitti) {
  io::write_tum((fs::path(out) / "trajectory.tum").string(), est);
  if (kitti) io::write_kitti_poses((fs::path(out) / "trajectory.kitti").string(), est);
}

std::vector<map::OccupiedVoxel> write_map(const std::string& out, const map::VdbMap& vdb, const io::Trajectory& est,
                                          const std::optional<io::Trajectory>& truth, double robot_height) {
  const fs::path o(out);
  std::vector<map::OccupiedVoxel> occupied = vdb.occupied_voxels();
  vdb.save((o / "map.vdb").string());
  std::error_code ec;
  fs::remove_all(o / "map_tiles", ec);  // an earlier windowed run's
  io::write_ply((o / "map.ply").string(), map::classified_cloud(occupied));
  const double voxel = vdb.config().voxel_size;
  io::write_png((o / "traversability.png").string(), traversability_image(occupied, voxel, robot_height, &vdb));
  viz::write_map_figures(out, occupied, voxel, est, truth, &vdb, robot_height);  // figures/
  return occupied;
}

TiledMap write_tiled_map(const std::string& out, map::VdbMap& vdb, const io::Trajectory& est,
                         const std::optional<io::Trajectory>& truth, double robot_height) {
  const fs::path o(out);
  TiledMap t;
  t.memory_mb = vdb.memory_mb();
  t.tiles = vdb.write_tiles((o / "map_tiles").string());
  std::error_code ec;
  fs::remove(o / "map.vdb", ec);  // an earlier unbounded run's
  map::VdbMap::for_each_tile((o / "map_tiles").string(), [&](const map::VdbMap& tile) {
    const std::vector<map::OccupiedVoxel> occ = tile.occupied_voxels();
    t.occupied.insert(t.occupied.end(), occ.begin(), occ.end());
    t.known += tile.num_known();
  });
  io::write_ply((o / "map.ply").string(), map::classified_cloud(t.occupied));
  // No map in memory to mark the seen cells from: the top views show the scored voxels only.
  const double voxel = vdb.config().voxel_size;
  io::write_png((o / "traversability.png").string(), traversability_image(t.occupied, voxel, robot_height, nullptr));
  viz::write_map_figures(out, t.occupied, voxel, est, truth, nullptr, robot_height);  // figures/
  return t;
}

void write_grid_layers(const std::string& dir, const grid::GridMap& m) {
  make_dir(dir);
  for (const std::string& name : m.layer_names())
    if (name.rfind("log_odds_", 0) != 0 && name != "elevation_scan")
      write_layer(dir, name, m.unwrapped(m.layer(name)), m.size(), m.size(), m.resolution());
  write_elevation_comparison(dir, m.unwrapped(m.layer(grid::layer::kElevation)), m.unwrapped(m.layer(grid::layer::kMerged)),
                             m.size(), m.size(), m.resolution());
}

void write_grid_truth(const std::string& dir, const eval::GridTruthResult& t) {
  make_dir(dir);
  const eval::Raster& r = t.raster;
  for (std::size_t i = 0; i < t.layer_names.size(); ++i) write_layer(dir, t.layer_names[i], t.layers[i], r.rows, r.cols, r.resolution);
  write_elevation_comparison(dir, t.layer(grid::layer::kElevation), t.layer(grid::layer::kMerged), r.rows, r.cols, r.resolution);
  const std::vector<float> rigid(t.rigid.begin(), t.rigid.end()), traversed(t.traversed.begin(), t.traversed.end());
  io::write_npy((fs::path(dir) / "true_obstacle.npy").string(), rigid, r.rows, r.cols);
  io::write_npy((fs::path(dir) / "traversed.npy").string(), traversed, r.rows, r.cols);
  io::write_png((fs::path(dir) / "evaluation.png").string(), evaluation_image(t));
}

void write_results_mcap(const std::string& path, const io::Trajectory& est, const map::VdbMap* vdb,
                        const grid::SemanticGrid* grid, const std::vector<odometry::Matrix6d>& covariances) {
  ros::ResultBag bag(path);
  const bool with_cov = covariances.size() == est.size();
  for (std::size_t k = 0; k < est.size(); ++k) {
    std::array<double, 36> c{};
    if (with_cov) Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(c.data()) = covariances[k];
    bag.add_pose(est.stamps[k], est.poses[k], with_cov ? &c : nullptr);
  }
  const double stamp = est.size() ? est.stamps.back() : 0.0;
  if (vdb) {
    const PointCloud classified = map::classified_cloud(*vdb);
    PointCloud cloud;
    cloud.xyz = classified.xyz;
    cloud.stamp = stamp;
    if (const ExtraField* p = classified.extra("p_trav")) cloud.add_extra("traversability").values = p->values;
    bag.add_traversability_cloud(cloud, "odom");
  }
  if (grid) {  // in the map's frame
    const grid::GridMap& m = grid->map();
    ros::GridLayers g;
    g.stamp = stamp;
    g.resolution = m.resolution();
    g.origin_x = m.origin().x() * m.resolution(), g.origin_y = m.origin().y() * m.resolution();
    g.rows = g.cols = m.size();
    for (const std::string& name : m.layer_names()) g.names.push_back(name), g.layers.push_back(m.unwrapped(m.layer(name)));
    bag.add_grid(g);
  }
  bag.close();
}

void write_frame_scores(const std::string& out, const Frame& f) {
  // Per point of the file: points the reader dropped (non-finite) get NaN / 255.
  const std::size_t file_points = f.scan_index.empty() ? f.cloud.size() : f.points_in_file;
  std::vector<float> score(file_points, std::numeric_limits<float>::quiet_NaN());
  std::vector<std::uint8_t> label(file_points, 255);
  for (std::size_t i = 0; i < f.scores.size(); ++i) {
    const std::size_t k = f.scan_index.empty() ? i : f.scan_index[i];
    score[k] = f.scores[i];
    label[k] = f.label4[i];
  }
  const std::string name = frame_name(f.index, ".bin");
  write_file_atomic((fs::path(out) / "scores" / name).string(),
                    std::string_view(reinterpret_cast<const char*>(score.data()), score.size() * sizeof(float)));
  write_file_atomic((fs::path(out) / "labels" / name).string(),
                    std::string_view(reinterpret_cast<const char*>(label.data()), label.size()));
}

void write_frame_fusion(const std::string& out, const Frame& f, const fusion::CameraModel& camera,
                        const SE3& T_camera_lidar, bool by_class, bool single) {
  if (!f.fused || f.images.empty()) return;
  const fs::path o(out);
  const std::string stem = single ? "" : frame_name(f.index, "");
  const fs::path ply = single ? o / "fused.ply" : o / "fused" / (stem + ".ply");
  const fs::path png = single ? o / "overlay.png" : o / "overlay" / (stem + ".png");
  io::write_ply(ply.string(), *f.fused);
  const io::Image8& rgb = f.images.back().images.rgb;
  io::write_png(png.string(), fusion::overlay(rgb, *f.fused, T_camera_lidar, camera,
                                              by_class ? fusion::OverlayColour::Class : fusion::OverlayColour::Range,
                                              &*f.fused, single ? std::max(1, camera.width / 640) : 1));
}

}  // namespace sylva::pipeline
