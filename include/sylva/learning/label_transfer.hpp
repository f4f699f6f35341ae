#pragma once
// Label transfer (D4.4 §3): labels of an aggregated labelled cloud moved to raw scan points
// (already in the aggregate's frame via their poses) by nearest neighbour within a distance.
#include <cstdint>
#include <vector>

#include "sylva/core/point_cloud.hpp"
#include "sylva/core/key_table.hpp"
#include "sylva/core/voxel_key.hpp"

namespace sylva::learning {

class LabelIndex {
 public:
  // `labelled_world` must outlive the index and carry labels.
  LabelIndex(const PointCloud& labelled_world, double max_distance);
  // Label of the nearest aggregate point within max_distance, 0 (unknown) if none.
  std::uint16_t label_at(const Eigen::Vector3d& p) const;
  std::vector<std::uint16_t> transfer(const std::vector<Eigen::Vector3d>& world_points) const;

 private:
  std::uint64_t key(const Eigen::Vector3d& p) const;
  const PointCloud* cloud_;
  double max_distance_, cell_;
  KeyTable table_;
  std::vector<int> start_, members_;
};

}  // namespace sylva::learning
