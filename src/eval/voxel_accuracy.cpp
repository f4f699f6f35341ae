#include "sylva/eval/voxel_accuracy.hpp"

#include "sylva/map/traversability.hpp"

namespace sylva::eval {
namespace {
std::uint64_t pack(const Eigen::Vector3i& k) {
  auto u = [](int v) { return std::uint64_t(std::uint32_t(v + (1 << 20)) & 0x1FFFFF); };
  return (u(k.x()) << 42) | (u(k.y()) << 21) | u(k.z());
}
}  // namespace

void VoxelLabelVotes::add(const map::VdbMap& vdb, const std::vector<Eigen::Vector3d>& points,
                          const std::vector<std::uint16_t>& labels, const Eigen::Vector3d& origin, double max_range) {
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const auto s = map::class_score(labels[i]);
    if (!s || (points[i] - origin).norm() > max_range) continue;
    Votes& v = votes_[pack(vdb.key(points[i]))];
    (*s > 0.5 ? v.traversable : v.other) += 1;
  }
}

VoxelAccuracy VoxelLabelVotes::evaluate(const map::VdbMap& vdb, const std::vector<map::OccupiedVoxel>& occupied) const {
  VoxelAccuracy a;
  a.occupied = occupied.size();
  for (const map::OccupiedVoxel& v : occupied) {
    a.traversable += v.p_traversability > 0.5f;
    const auto it = votes_.find(pack(v.key));
    if (it == votes_.end() || !vdb.traversability_probability(v.center)) continue;
    ++a.evaluated;
    a.correct += (v.p_traversability > 0.5f) == (it->second.traversable > it->second.other);
  }
  return a;
}

}  // namespace sylva::eval
