#pragma once
// Range filter and voxel downsampling (KISS-ICP preprocessing, D4.4 §2.2.2).
#include <cstddef>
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

// The same selection as indices into points (voxel_downsample(points, v)[k] == points[result[k]]).
std::vector<std::size_t> voxel_downsample_indices(const std::vector<Eigen::Vector3d>& points, double voxel_size);

// KISS-ICP double downsampling: {merge cloud at 0.5 v, registration keypoints at 1.5 v of the merge cloud}.
std::pair<std::vector<Eigen::Vector3d>, std::vector<Eigen::Vector3d>> double_downsample(
    const std::vector<Eigen::Vector3d>& points, double voxel_size);

// double_downsample as indices into points: {merge, keypoints}. The LiDAR-only odometry selects on
// the predicted deskew and re-deskews the selected raw points with the registered motion.
struct DownsampleIndices {
  std::vector<std::size_t> merge, keypoints;
};
DownsampleIndices double_downsample_indices(const std::vector<Eigen::Vector3d>& points, double voxel_size);

}  // namespace sylva::odometry
