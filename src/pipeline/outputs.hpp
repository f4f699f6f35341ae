#pragma once
// The files the commands write into --out (docs/formats.md), each atomically.
#include <optional>
#include <string>

#include "sylva/eval/grid_truth.hpp"
#include "sylva/grid/semantic_grid.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/map/vdb_map.hpp"
#include "sylva/pipeline/frame.hpp"

namespace sylva::pipeline {

// trajectory.tum (+ trajectory.kitti).
void write_trajectory(const std::string& out, const io::Trajectory& est, bool kitti);
// map.vdb, map.ply (the traversability classified cloud), traversability.png, figures/ (the top
// views within robot_height above the ground); returns the occupied voxels (report, evaluation).
std::vector<map::OccupiedVoxel> write_map(const std::string& out, const map::VdbMap& vdb, const io::Trajectory& est,
                                          const std::optional<io::Trajectory>& truth, double robot_height);
// A windowed map (map.window.radius, issue 22): map_tiles/ (one .vdb per tile: the global map,
// VdbMap::load opens the directory) instead of map.vdb, and the files above from the occupied
// voxels gathered one tile at a time (memory: the window plus the occupied voxels).
struct TiledMap {
  std::vector<map::OccupiedVoxel> occupied;
  std::size_t known = 0, tiles = 0;
  double memory_mb = 0;  // the window's, at the end
};
TiledMap write_tiled_map(const std::string& out, map::VdbMap& vdb, const io::Trajectory& est,
                         const std::optional<io::Trajectory>& truth, double robot_height);
// DIR/NAME.npy + NAME.png for every output layer of the window, and elevation_vs_merged.png.
void write_grid_layers(const std::string& dir, const grid::GridMap& window);
// DIR/ with the recorded layers on the world raster, the truth masks and evaluation.png (ON Fig. 7).
void write_grid_truth(const std::string& dir, const eval::GridTruthResult& r);
// Odometry + /tf + Path, the traversability classified cloud and the final grid as ROS 2 messages.
// covariances: per pose of est (odometry's registration covariance, issue 24), or empty.
void write_results_mcap(const std::string& path, const io::Trajectory& est, const map::VdbMap* vdb,
                        const grid::SemanticGrid* grid, const std::vector<odometry::Matrix6d>& covariances = {});
// classify: scores/NNNNNN.bin (float32) and labels/NNNNNN.bin (uint8 Label4) per point of the file.
void write_frame_scores(const std::string& out, const Frame& f);
// fuse: the scan at the image time with its classes, and the projection overlay.
void write_frame_fusion(const std::string& out, const Frame& f, const fusion::CameraModel& camera,
                        const SE3& T_camera_lidar, bool by_class, bool single);

}  // namespace sylva::pipeline
