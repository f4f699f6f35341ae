#pragma once
// Voxel traversability accuracy of a VDB map (report.json map.voxel_traversability_accuracy): the
// labelled points that fell into each voxel over the whole run vote for traversable / not
// traversable (the simulator's classes); occupied voxels with fused scores, thresholded at p > 0.5
// (D4.4 §4.1), are compared with the majority. Needs only the map's voxel keys while the run goes,
// so it runs beside the mapping, not inside it.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/key_table.hpp"
#include "sylva/map/vdb_map.hpp"  // OccupiedVoxel

namespace sylva::eval {

struct VoxelAccuracy {
  std::size_t occupied = 0, traversable = 0, evaluated = 0, correct = 0;
  double accuracy() const { return evaluated ? double(correct) / double(evaluated) : 0.0; }
};

class VoxelLabelVotes {
 public:
  explicit VoxelLabelVotes(double voxel_size) : inv_voxel_size_(1.0 / voxel_size) {}
  // World points with their classes; points farther than max_range from origin don't vote.
  void add(const std::vector<Eigen::Vector3d>& points, const std::vector<std::uint16_t>& labels,
           const Eigen::Vector3d& origin, double max_range);
  bool empty() const { return votes_.empty(); }
  VoxelAccuracy evaluate(const std::vector<map::OccupiedVoxel>& occupied) const;

 private:
  struct Votes {
    std::uint32_t traversable = 0, other = 0;
  };
  double inv_voxel_size_;
  KeyTable index_;            // packed voxel key -> index into votes_
  std::vector<Votes> votes_;
};

}  // namespace sylva::eval
