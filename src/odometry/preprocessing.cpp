// Range filter and voxel downsampling (KISS-ICP preprocessing).
#include "sylva/odometry/preprocessing.hpp"

#include "sylva/core/key_table.hpp"
#include "sylva/core/voxel_key.hpp"

#include <cmath>

#include "sylva/odometry/voxel_hash_map.hpp"

namespace sylva::odometry {


std::vector<std::size_t> range_filter_indices(const std::vector<Eigen::Vector3d>& points, double min_range,
                                              double max_range) {
  std::vector<std::size_t> idx;
  idx.reserve(points.size());
  const double lo = min_range * min_range, hi = max_range * max_range;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double r2 = points[i].squaredNorm();
    if (std::isfinite(r2) && r2 >= lo && r2 <= hi) idx.push_back(i);
  }
  return idx;
}

std::vector<Eigen::Vector3d> range_filter(const std::vector<Eigen::Vector3d>& points, double min_range,
                                          double max_range) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i : range_filter_indices(points, min_range, max_range)) out.push_back(points[i]);
  return out;
}

std::vector<std::size_t> voxel_downsample_indices(const std::vector<Eigen::Vector3d>& points, double voxel_size) {
  KeyTable seen(points.size() / 4);
  std::vector<std::size_t> out;
  out.reserve(points.size() / 4 + 1);
  const double inv = 1.0 / voxel_size;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::int32_t next = std::int32_t(seen.size());
    if (seen.insert(pack_key(voxel_key(points[i], inv)), next) == next) out.push_back(i);  // first point of its voxel
  }
  return out;
}

std::vector<Eigen::Vector3d> voxel_downsample(const std::vector<Eigen::Vector3d>& points, double voxel_size) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i : voxel_downsample_indices(points, voxel_size)) out.push_back(points[i]);
  return out;
}

std::pair<std::vector<Eigen::Vector3d>, std::vector<Eigen::Vector3d>> double_downsample(
    const std::vector<Eigen::Vector3d>& points, double voxel_size) {
  std::vector<Eigen::Vector3d> merge = voxel_downsample(points, 0.5 * voxel_size);
  std::vector<Eigen::Vector3d> keypoints = voxel_downsample(merge, 1.5 * voxel_size);
  return {std::move(merge), std::move(keypoints)};
}

DownsampleIndices double_downsample_indices(const std::vector<Eigen::Vector3d>& points, double voxel_size) {
  DownsampleIndices d;
  d.merge = voxel_downsample_indices(points, 0.5 * voxel_size);
  std::vector<Eigen::Vector3d> merge(d.merge.size());
  for (std::size_t k = 0; k < d.merge.size(); ++k) merge[k] = points[d.merge[k]];
  for (std::size_t k : voxel_downsample_indices(merge, 1.5 * voxel_size)) d.keypoints.push_back(d.merge[k]);
  return d;
}

}  // namespace sylva::odometry

