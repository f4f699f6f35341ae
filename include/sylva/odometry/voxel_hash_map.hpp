#pragma once
// The local map M of D4.4 §2.2.2: a voxel hash map with a bounded number of points
// per voxel (KISS-ICP), pruned by distance from the current position.
//
// Layout for the nearest-neighbour search, which is most of the odometry's time:
// an open-addressing table whose slots hold the voxel key and its index (one cache
// line per probe), and each voxel's points in one contiguous block of the point
// arena. std::unordered_map<key, std::vector> cost three dependent cache misses per
// probed voxel and made a 1 M-point map 5x slower (docs/RESULTS.md).
#include <cstddef>
#include <cstdint>
#include <limits>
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

 private:
  double voxel_size_, max_distance_;
  int max_points_per_voxel_;
  double min_sq_spacing_;
  struct Slot {
    Eigen::Vector3i key;
    std::int32_t voxel = -1;  // index into keys_/counts_, -1 = empty slot
  };
  std::int32_t find(const Eigen::Vector3i& key) const;
  std::int32_t find_or_add(const Eigen::Vector3i& key);
  void rebuild_table(std::size_t min_capacity);

  std::size_t cap_;                     // points per voxel
  std::vector<Eigen::Vector3i> keys_;   // per voxel, in insertion order
  std::vector<std::uint16_t> counts_;   // per voxel
  std::vector<Eigen::Vector3d> points_; // voxel v's points at [v * cap_, v * cap_ + counts_[v])
  std::vector<Slot> table_;             // power-of-two size, load <= 1/2, linear probing
};

}  // namespace sylva::odometry
