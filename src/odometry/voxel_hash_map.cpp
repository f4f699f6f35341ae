// The local voxel map (D4.4 §2.2.2, KISS-ICP VoxelHashMap).
#include "sylva/odometry/voxel_hash_map.hpp"

#include <cmath>
#include <limits>

#include "sylva/odometry/preprocessing.hpp"

namespace sylva::odometry {

VoxelHashMap::VoxelHashMap(double voxel_size, double max_distance, int max_points_per_voxel)
    : voxel_size_(voxel_size), max_distance_(max_distance), max_points_per_voxel_(max_points_per_voxel) {
  const double spacing = voxel_size / std::sqrt(double(std::max(1, max_points_per_voxel)));
  min_sq_spacing_ = spacing * spacing;
}

std::size_t VoxelHashMap::num_points() const {
  std::size_t n = 0;
  for (const auto& [k, v] : map_) n += v.size();
  return n;
}

void VoxelHashMap::update(const std::vector<Eigen::Vector3d>& points, const SE3& pose) {
  std::vector<Eigen::Vector3d> world(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) world[i] = pose * points[i];
  add_points(world);
  remove_far(pose.translation());
}

void VoxelHashMap::add_points(const std::vector<Eigen::Vector3d>& points) {
  const std::size_t cap = std::size_t(std::max(1, max_points_per_voxel_));
  for (const auto& p : points) {
    auto& voxel = map_[voxel_of(p, voxel_size_)];
    if (voxel.size() >= cap) continue;
    bool far_enough = true;
    for (const auto& q : voxel)
      if ((q - p).squaredNorm() < min_sq_spacing_) {
        far_enough = false;
        break;
      }
    if (far_enough) {
      if (voxel.empty()) voxel.reserve(cap);
      voxel.push_back(p);
    }
  }
}

void VoxelHashMap::remove_far(const Eigen::Vector3d& origin) {
  const double d2 = max_distance_ * max_distance_;
  for (auto it = map_.begin(); it != map_.end();) {
    if (it->second.empty() || (it->second.front() - origin).squaredNorm() > d2)
      it = map_.erase(it);
    else
      ++it;
  }
}

std::vector<Eigen::Vector3d> VoxelHashMap::point_cloud() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(num_points());
  for (const auto& [k, v] : map_) out.insert(out.end(), v.begin(), v.end());
  return out;
}

std::pair<Eigen::Vector3d, double> VoxelHashMap::closest_neighbor(const Eigen::Vector3d& q) const {
  const Eigen::Vector3i c = voxel_of(q, voxel_size_);
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = map_.find(Eigen::Vector3i(c.x() + dx, c.y() + dy, c.z() + dz));
        if (it == map_.end()) continue;
        for (const auto& p : it->second) {
          const double d2 = (p - q).squaredNorm();
          if (d2 < best_d2) best_d2 = d2, best = p;
        }
      }
  return {best, std::sqrt(best_d2)};
}

}  // namespace sylva::odometry
