#pragma once
// The local map M of D4.4 §2.2.2: a voxel hash map with a bounded number of points
// per voxel (KISS-ICP), pruned by distance from the current position.
//
// Layout for the nearest-neighbour search, which is most of the odometry's time: the voxel keys
// in core's KeyTable (open addressing) mapping to a voxel index, and each voxel's points in one
// contiguous block of the point arena. std::unordered_map<key, std::vector> cost three dependent
// cache misses per probed voxel.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/key_table.hpp"
#include "sylva/core/lie.hpp"
#include "sylva/core/voxel_key.hpp"

namespace sylva::odometry {

class VoxelHashMap {
 public:
  VoxelHashMap(double voxel_size, double max_distance, int max_points_per_voxel);

  void clear();
  bool empty() const { return keys_.empty(); }
  std::size_t num_voxels() const { return keys_.size(); }
  std::size_t num_points() const;
  double voxel_size() const { return voxel_size_; }

  // Transforms points (base frame) by pose into the map, adds them, prunes far voxels.
  void update(const std::vector<Eigen::Vector3d>& points, const SE3& pose);
  // Adds world-frame points; a voxel keeps at most max_points_per_voxel points, each at
  // least voxel_size / sqrt(max_points_per_voxel) from the others (KISS-ICP).
  void add_points(const std::vector<Eigen::Vector3d>& points);
  // Removes voxels whose first point is farther than max_distance from origin.
  void remove_far(const Eigen::Vector3d& origin);
  // All map points (deterministic for a given insertion history).
  std::vector<Eigen::Vector3d> point_cloud() const;

  // Nearest map point among the 27 voxels around q, and its distance (infinity if none). Only
  // points closer than max_distance count: voxels farther than it are not even looked up.
  std::pair<Eigen::Vector3d, double> closest_neighbor(
      const Eigen::Vector3d& q, double max_distance = std::numeric_limits<double>::infinity()) const;
  // Map points within radius (at most voxel_size) of q, appended to out.
  void neighbors(const Eigen::Vector3d& q, double radius, std::vector<Eigen::Vector3d>& out) const;

 private:
  double voxel_size_, inv_voxel_size_, max_distance_;
  int max_points_per_voxel_;
  double min_sq_spacing_;
  std::int32_t find(const VoxelKey& key) const { return table_.find(pack_key(key)); }
  std::int32_t find_or_add(const VoxelKey& key);
  void rebuild_table();

  std::size_t cap_;                     // points per voxel
  std::vector<VoxelKey> keys_;          // per voxel, in insertion order
  std::vector<std::uint16_t> counts_;   // per voxel
  std::vector<Eigen::Vector3d> points_; // voxel v's points at [v * cap_, v * cap_ + counts_[v])
  KeyTable table_;                      // packed key -> voxel index
};

}  // namespace sylva::odometry
