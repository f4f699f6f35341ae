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

std::vector<Eigen::Vector3d> voxel_downsample(const std::vector<Eigen::Vector3d>& points, double voxel_size) {
  KeyTable seen(points.size() / 4);
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size() / 4 + 1);
  const double inv = 1.0 / voxel_size;
  for (const auto& p : points) {
    const std::int32_t next = std::int32_t(seen.size());
    if (seen.insert(pack_key(voxel_key(p, inv)), next) == next) out.push_back(p);  // first point of its voxel
  }
  return out;
}

std::pair<std::vector<Eigen::Vector3d>, std::vector<Eigen::Vector3d>> double_downsample(
    const std::vector<Eigen::Vector3d>& points, double voxel_size) {
  std::vector<Eigen::Vector3d> merge = voxel_downsample(points, 0.5 * voxel_size);
  std::vector<Eigen::Vector3d> keypoints = voxel_downsample(merge, kKeypointVoxelFactor * voxel_size);
  return {std::move(merge), std::move(keypoints)};
}

}  // namespace sylva::odometry
