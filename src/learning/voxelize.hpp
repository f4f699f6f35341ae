#pragma once
// Voxelisation of a scan at NetConfig::voxel_size with point-to-voxel map (D4.4 §3).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "kernel_map.hpp"
#include "sylva/learning/config.hpp"

namespace sylva::learning {

struct VoxelScan {
  Level grid;                             // unique voxel coordinates and their hash (pyramid level 0)
  std::vector<float> feats;               // kInFeatures per voxel: mean of 1, z / 2, range / 20
  std::vector<std::int32_t> point_voxel;  // per point, -1 outside the range gate
  std::vector<std::uint8_t> label;        // per voxel majority 4-class label (kIgnore if none)
  std::vector<float> target;              // per voxel traversability target of the majority class, NaN if none
  std::vector<std::uint64_t> keys;        // scratch: per point voxel key
  int size() const { return int(feats.size() / kInFeatures); }  // also once `grid` moved into a pyramid
};

// Points in the sensor frame; `labels` (sylva classes) may be null. The `out` form reuses the
// buffers of `out` (the previous scan's).
VoxelScan voxelize(const std::vector<Eigen::Vector3f>& points, const std::uint16_t* labels, const NetConfig& cfg);
void voxelize(const std::vector<Eigen::Vector3f>& points, const std::uint16_t* labels, const NetConfig& cfg,
              VoxelScan& out);

}  // namespace sylva::learning
