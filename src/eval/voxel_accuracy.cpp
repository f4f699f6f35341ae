#include "sylva/eval/voxel_accuracy.hpp"

#include "sylva/core/classes.hpp"
#include "sylva/core/voxel_key.hpp"

namespace sylva::eval {

void VoxelLabelVotes::add(const std::vector<Eigen::Vector3d>& points, const std::vector<std::uint16_t>& labels,
                          const Eigen::Vector3d& origin, double max_range) {
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const auto s = traversability_target(labels[i]);
    if (!s || (points[i] - origin).norm() > max_range) continue;
    const std::int32_t next = std::int32_t(votes_.size());
    const std::int32_t k = index_.insert(pack_key(voxel_key(points[i], inv_voxel_size_)), next);
    if (k == next) votes_.emplace_back();
    Votes& v = votes_[std::size_t(k)];
    (*s > 0.5 ? v.traversable : v.other) += 1;
  }
}

VoxelAccuracy VoxelLabelVotes::evaluate(const std::vector<map::OccupiedVoxel>& occupied) const {
  VoxelAccuracy a;
  a.occupied = occupied.size();
  for (const map::OccupiedVoxel& v : occupied) {
    a.traversable += v.p_traversability > 0.5f;
    const std::int32_t k = index_.find(pack_key(v.key));
    if (k < 0 || !v.scored) continue;
    const Votes& votes = votes_[std::size_t(k)];
    ++a.evaluated;
    a.correct += (v.p_traversability > 0.5f) == (votes.traversable > votes.other);
  }
  return a;
}

}  // namespace sylva::eval
