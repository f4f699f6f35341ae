#pragma once
// The local map M of D4.4 §2.2.2: a voxel hash map with a bounded number of points
// per voxel (KISS-ICP), pruned by distance from the current position.
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/lie.hpp"

namespace sylva::odometry {

struct VoxelKeyHash {
  std::size_t operator()(const Eigen::Vector3i& k) const {
    // splitmix64-style mix of the packed coordinates: few collisions on dense grids.
    std::uint64_t h = (std::uint64_t(std::uint32_t(k.x())) * 0x9E3779B97F4A7C15ull) ^
                      (std::uint64_t(std::uint32_t(k.y())) * 0xC2B2AE3D27D4EB4Full) ^
                      (std::uint64_t(std::uint32_t(k.z())) * 0x165667B19E3779F9ull);
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
    return std::size_t(h);
  }
};

class VoxelHashMap {
 public:
  VoxelHashMap(double voxel_size, double max_distance, int max_points_per_voxel);

  void clear() { map_.clear(); }
  bool empty() const { return map_.empty(); }
  std::size_t num_voxels() const { return map_.size(); }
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

  // Nearest map point among the 27 voxels around q, and its distance (infinity if none).
  std::pair<Eigen::Vector3d, double> closest_neighbor(const Eigen::Vector3d& q) const;

 private:
  double voxel_size_, max_distance_;
  int max_points_per_voxel_;
  double min_sq_spacing_;
  std::unordered_map<Eigen::Vector3i, std::vector<Eigen::Vector3d>, VoxelKeyHash> map_;
};

}  // namespace sylva::odometry
