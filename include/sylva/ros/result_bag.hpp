#pragma once
// sylva's results as ROS 2 messages in one MCAP file that Foxglove opens and
// `ros2 bag play` replays: poses (nav_msgs/Odometry + /tf, nav_msgs/Path at close),
// traversability clouds (PointCloud2 with a `traversability` field) and grids
// (grid_map_msgs/GridMap). Schemas are embedded (ros2msg).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/ros/mcap.hpp"
#include "sylva/ros/messages.hpp"

namespace sylva::ros {

struct ResultBagOptions {
  std::string odom_frame = "odom", base_frame = "base_link";
  std::string odometry_topic = "/sylva/odometry", path_topic = "/sylva/path";
  std::string cloud_topic = "/sylva/traversability", grid_topic = "/sylva/grid";
};

// A 2.5D grid as sylva stores it: row r = y index, column c = x index, cell (0, 0) at the
// minimum corner (origin_x, origin_y); one row-major rows x cols array per layer.
struct GridLayers {
  double stamp = 0.0, resolution = 0.1, origin_x = 0.0, origin_y = 0.0;
  int rows = 0, cols = 0;
  std::string frame = "odom";
  std::vector<std::string> names;
  std::vector<std::vector<float>> layers;
};

// grid_map's layout: index (i, j) has i growing with decreasing x and j with decreasing y,
// (0, 0) at the maximum corner, data column-major; pose = the map centre.
GridMap to_grid_map(const GridLayers& grid);

class ResultBag {
 public:
  explicit ResultBag(const std::string& path, ResultBagOptions options = {});
  // T_odom_base at time t: an Odometry message and a /tf transform; kept for the Path. covariance:
  // the pose's, row-major over (x, y, z, rx, ry, rz) as nav_msgs/Odometry has it; null: all zero.
  void add_pose(double t, const SE3& T_odom_base, const std::array<double, 36>* covariance = nullptr);
  // The cloud must carry an extra field named "traversability".
  void add_traversability_cloud(const PointCloud& cloud, const std::string& frame);
  void add_grid(const GridLayers& grid);
  // Writes the Path of all poses, then the file.
  void close();

 private:
  ResultBagOptions opt_;
  McapWriter w_;
  std::uint16_t odom_ch_, tf_ch_;
  int path_ch_ = -1, cloud_ch_ = -1, grid_ch_ = -1;
  Path path_;
};

}  // namespace sylva::ros
