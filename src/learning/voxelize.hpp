#pragma once
// Voxelisation of a scan at NetConfig::voxel_size with point-to-voxel map and the input features
// (D4.4 §3; mounting-independent features: issue 20).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "ground.hpp"
#include "kernel_map.hpp"
#include "sylva/learning/config.hpp"

namespace sylva::learning {

// A scan as the network reads it: points in the base frame (the sensor's extrinsic applied, so
// that tilt and height do not depend on how the sensor is mounted) and the sensor's position
// there; the range gate measures from the sensor. Legacy models (NetConfig::input "sensor") read
// sensor-frame points (sensor at the origin).
struct NetPoints {
  std::vector<Eigen::Vector3f> xyz;
  Eigen::Vector3f sensor = Eigen::Vector3f::Zero();
};

struct VoxelScan {
  Level grid;                             // unique voxel coordinates and their hash (pyramid level 0)
  std::vector<float> feats;               // kInFeatures per voxel, means over its points (features_doc)
  std::vector<std::int32_t> point_voxel;  // per point, -1 outside the range gate
  std::vector<std::uint8_t> label;        // per voxel majority 4-class label (kIgnore if none)
  std::vector<float> target;              // per voxel traversability target of the majority class, NaN if none
  std::vector<std::uint64_t> keys;        // scratch: per point voxel key
  std::vector<std::uint8_t> in_gate;      // scratch: per point inside the range gate
  GroundEstimate ground;                  // scratch: the scan's ground estimate ("ground" input)
  int size() const { return int(feats.size() / kInFeatures); }  // also once `grid` moved into a pyramid
};

// Input features per voxel, by NetConfig::input:
//   "ground" (issue 20): 1, height above the scan's local ground estimate / 2 m (clamped to
//            [-1, 5]), horizontal distance from the sensor / 20 m;
//   "sensor" (issue 5):  1, z in the sensor frame / 2 m, range / 20 m.
// `labels` (sylva classes) may be null. The `out` form reuses the buffers of `out` (the previous scan's).
VoxelScan voxelize(const NetPoints& points, const std::uint16_t* labels, const NetConfig& cfg);
void voxelize(const NetPoints& points, const std::uint16_t* labels, const NetConfig& cfg, VoxelScan& out);

}  // namespace sylva::learning
