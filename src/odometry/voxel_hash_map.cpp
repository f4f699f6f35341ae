// The local voxel map (D4.4 §2.2.2, KISS-ICP VoxelHashMap).
#include "sylva/odometry/voxel_hash_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sylva/odometry/preprocessing.hpp"

namespace sylva::odometry {

VoxelHashMap::VoxelHashMap(double voxel_size, double max_distance, int max_points_per_voxel)
    : voxel_size_(voxel_size),
      inv_voxel_size_(1.0 / voxel_size),
      max_distance_(max_distance),
      max_points_per_voxel_(max_points_per_voxel),
      cap_(std::size_t(std::clamp(max_points_per_voxel, 1, 65535))) {
  const double spacing = voxel_size / std::sqrt(double(std::max(1, max_points_per_voxel)));
  min_sq_spacing_ = spacing * spacing;
  rebuild_table();
}

void VoxelHashMap::clear() {
  keys_.clear();
  counts_.clear();
  points_.clear();
  rebuild_table();
}

std::size_t VoxelHashMap::num_points() const {
  std::size_t n = 0;
  for (auto c : counts_) n += c;
  return n;
}

void VoxelHashMap::rebuild_table() {
  table_.reset(keys_.size());
  for (std::size_t v = 0; v < keys_.size(); ++v) table_.insert(pack_key(keys_[v]), std::int32_t(v));
}

std::int32_t VoxelHashMap::find_or_add(const VoxelKey& key) {
  const std::int32_t next = std::int32_t(keys_.size());
  const std::int32_t v = table_.insert(pack_key(key), next);
  if (v == next) {
    keys_.push_back(key);
    counts_.push_back(0);
    points_.resize(points_.size() + cap_);
  }
  return v;
}

void VoxelHashMap::update(const std::vector<Eigen::Vector3d>& points, const SE3& pose) {
  std::vector<Eigen::Vector3d> world(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) world[i] = pose * points[i];
  add_points(world);
  remove_far(pose.translation());
}

void VoxelHashMap::add_points(const std::vector<Eigen::Vector3d>& points) {
  for (const auto& p : points) {
    const std::int32_t v = find_or_add(voxel_key(p, inv_voxel_size_));
    std::uint16_t& n = counts_[v];
    if (n >= cap_) continue;
    const Eigen::Vector3d* block = &points_[std::size_t(v) * cap_];
    bool far_enough = true;
    for (std::uint16_t k = 0; k < n && far_enough; ++k) far_enough = (block[k] - p).squaredNorm() >= min_sq_spacing_;
    if (far_enough) points_[std::size_t(v) * cap_ + n++] = p;
  }
}

void VoxelHashMap::remove_far(const Eigen::Vector3d& origin) {
  // Compact in order (deterministic), then re-index the table once.
  const double d2 = max_distance_ * max_distance_;
  std::size_t kept = 0;
  for (std::size_t v = 0; v < keys_.size(); ++v) {
    if (counts_[v] == 0 || (points_[v * cap_] - origin).squaredNorm() > d2) continue;
    if (kept != v) {
      keys_[kept] = keys_[v];
      counts_[kept] = counts_[v];
      std::copy_n(points_.begin() + std::ptrdiff_t(v * cap_), counts_[v], points_.begin() + std::ptrdiff_t(kept * cap_));
    }
    ++kept;
  }
  if (kept == keys_.size()) return;
  keys_.resize(kept);
  counts_.resize(kept);
  points_.resize(kept * cap_);
  rebuild_table();
}

std::vector<Eigen::Vector3d> VoxelHashMap::point_cloud() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(num_points());
  for (std::size_t v = 0; v < keys_.size(); ++v)
    out.insert(out.end(), points_.begin() + std::ptrdiff_t(v * cap_),
               points_.begin() + std::ptrdiff_t(v * cap_ + counts_[v]));
  return out;
}

std::pair<Eigen::Vector3d, double> VoxelHashMap::closest_neighbor(const Eigen::Vector3d& q, double max_distance) const {
  const VoxelKey c = voxel_key(q, inv_voxel_size_);
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  double best_d2 = max_distance * max_distance;
  bool found = false;
  // The query's own voxel first, then the 26 around it; a neighbour whose cube is farther
  // than the best point so far cannot hold a closer one and is skipped before its lookup.
  // Same answer as scanning all 27, a fraction of the work once a close point is found.
  const Eigen::Vector3d lo = voxel_corner(c, voxel_size_);
  const Eigen::Vector3d below = q - lo, above = lo + Eigen::Vector3d::Constant(voxel_size_) - q;
  for (const auto& d : kNeighbourhood27) {
    double box2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double gap = d[a] < 0 ? below[a] : d[a] > 0 ? above[a] : 0.0;
      box2 += gap * gap;
    }
    if (box2 >= best_d2) continue;
    const std::int32_t v = find(VoxelKey(c.x() + d[0], c.y() + d[1], c.z() + d[2]));
    if (v < 0) continue;
    const Eigen::Vector3d* block = &points_[std::size_t(v) * cap_];
    for (std::uint16_t k = 0; k < counts_[v]; ++k) {
      const double d2 = (block[k] - q).squaredNorm();
      if (d2 < best_d2) best_d2 = d2, best = block[k], found = true;
    }
  }
  return {best, found ? std::sqrt(best_d2) : std::numeric_limits<double>::infinity()};
}

void VoxelHashMap::neighbors(const Eigen::Vector3d& q, double radius, std::vector<Eigen::Vector3d>& out) const {
  // Only the voxels the sphere's bounding box touches: 8 at most for radius <= voxel_size / 2.
  radius = std::min(radius, voxel_size_);
  const VoxelKey lo = voxel_key(q - Eigen::Vector3d::Constant(radius), inv_voxel_size_);
  const VoxelKey hi = voxel_key(q + Eigen::Vector3d::Constant(radius), inv_voxel_size_);
  const double r2 = radius * radius;
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) {
        // Skip a voxel whose cube lies farther than radius before looking it up.
        const Eigen::Vector3d corner = voxel_corner(VoxelKey(x, y, z), voxel_size_);
        const Eigen::Vector3d gap = (corner - q).cwiseMax(q - corner - Eigen::Vector3d::Constant(voxel_size_)).cwiseMax(0.0);
        if (gap.squaredNorm() > r2) continue;
        const std::int32_t v = find(VoxelKey(x, y, z));
        if (v < 0) continue;
        const Eigen::Vector3d* block = &points_[std::size_t(v) * cap_];
        for (std::uint16_t k = 0; k < counts_[v]; ++k)
          if ((block[k] - q).squaredNorm() <= r2) out.push_back(block[k]);
      }
}

}  // namespace sylva::odometry
