#pragma once
// Range filter and voxel downsampling (KISS-ICP preprocessing, D4.4 §2.2.2).
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace sylva::odometry {

// Indices of the points with min_range <= |p| <= max_range (finite only), in input order.
std::vector<std::size_t> range_filter_indices(const std::vector<Eigen::Vector3d>& points, double min_range,
                                              double max_range);
std::vector<Eigen::Vector3d> range_filter(const std::vector<Eigen::Vector3d>& points, double min_range,
                                          double max_range);

// Keeps the first point (in input order) of every voxel: deterministic.
std::vector<Eigen::Vector3d> voxel_downsample(const std::vector<Eigen::Vector3d>& points, double voxel_size);

// KISS-ICP's voxel of the registration keypoints, in units of the map voxel v.
inline constexpr double kKeypointVoxelFactor = 1.5;

// KISS-ICP double downsampling: {merge cloud at 0.5 v, registration keypoints at kKeypointVoxelFactor v of
// the merge cloud}.
std::pair<std::vector<Eigen::Vector3d>, std::vector<Eigen::Vector3d>> double_downsample(
    const std::vector<Eigen::Vector3d>& points, double voxel_size);

}  // namespace sylva::odometry
