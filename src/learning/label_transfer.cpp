#include "sylva/learning/label_transfer.hpp"

#include <cmath>

#include "sylva/core/key_table.hpp"
#include "sylva/core/voxel_key.hpp"

namespace sylva::learning {

LabelIndex::LabelIndex(const PointCloud& labelled_world, double max_distance)
    : cloud_(&labelled_world), max_distance_(max_distance), cell_(max_distance) {
  // Bucket the points by cell (one bucket per cell: a CSR layout).
  KeyTable table(labelled_world.size() / 4);
  std::vector<std::int32_t> cell_of(labelled_world.size());
  std::vector<int> counts;
  for (std::size_t i = 0; i < labelled_world.size(); ++i) {
    const Eigen::Vector3d& p = labelled_world.xyz[i];
    const int row = table.insert(key(p), int(counts.size()));
    if (row == int(counts.size())) counts.push_back(0);
    ++counts[row];
    cell_of[i] = row;
  }
  start_.assign(counts.size() + 1, 0);
  for (std::size_t c = 0; c < counts.size(); ++c) start_[c + 1] = start_[c] + counts[c];
  members_.resize(labelled_world.size());
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < cell_of.size(); ++i) members_[fill[cell_of[i]]++] = int(i);
  table_ = std::move(table);
}

std::uint64_t LabelIndex::key(const Eigen::Vector3d& p) const { return pack_key(voxel_key(p, 1.0 / cell_)); }

std::uint16_t LabelIndex::label_at(const Eigen::Vector3d& p) const {
  const VoxelKey c = voxel_key(p, 1.0 / cell_);
  double best = max_distance_ * max_distance_;
  int best_i = -1;
  for (const auto& d : kNeighbourhood27) {
    const int cell = table_.find(pack_key(c.x() + d[0], c.y() + d[1], c.z() + d[2]));
    if (cell < 0) continue;
    for (int j = start_[cell]; j < start_[cell + 1]; ++j) {
      const double d2 = (cloud_->xyz[members_[j]] - p).squaredNorm();
      if (d2 <= best) best = d2, best_i = members_[j];
    }
  }
  return best_i < 0 ? 0 : cloud_->label[best_i];
}

std::vector<std::uint16_t> LabelIndex::transfer(const std::vector<Eigen::Vector3d>& world_points) const {
  std::vector<std::uint16_t> out(world_points.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = label_at(world_points[i]);
  return out;
}

}  // namespace sylva::learning
