#include "voxelize.hpp"

#include <array>
#include <cmath>
#include <limits>

#include "sylva/learning/coord_hash.hpp"
#include "sylva/core/classes.hpp"
#include "sylva/learning/labels.hpp"

namespace sylva::learning {

VoxelScan voxelize(const std::vector<Eigen::Vector3f>& points, const std::uint16_t* labels, const NetConfig& cfg) {
  VoxelScan v;
  const std::size_t n = points.size();
  v.point_voxel.assign(n, -1);
  CoordHash table(n / 2);
  std::vector<int> count;
  std::vector<std::array<std::uint16_t, kNumClasses>> votes;
  const float inv = float(1.0 / cfg.voxel_size);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = points[i];
    const float r = p.norm();
    if (!(r >= cfg.min_range && r <= cfg.max_range)) continue;
    const int c[3] = {int(std::floor(p.x() * inv)), int(std::floor(p.y() * inv)), int(std::floor(p.z() * inv))};
    const int row = table.insert(pack_coord(c[0], c[1], c[2]), v.size());
    if (row == v.size()) {
      v.coords.insert(v.coords.end(), c, c + 3);
      v.feats.insert(v.feats.end(), kInFeatures, 0.f);
      count.push_back(0);
      if (labels) votes.push_back({});
    }
    v.point_voxel[i] = row;
    float* f = &v.feats[std::size_t(row) * kInFeatures];
    f[0] += 1.f;
    f[1] += p.z() / 2.f;
    f[2] += r / 20.f;
    ++count[row];
    if (labels && labels[i] < kNumClasses) ++votes[row][labels[i]];
  }
  for (int j = 0; j < v.size(); ++j)
    for (int f = 0; f < kInFeatures; ++f) v.feats[std::size_t(j) * kInFeatures + f] /= float(count[j]);
  if (labels) {
    v.label.assign(v.size(), kIgnore);
    v.target.assign(v.size(), std::numeric_limits<float>::quiet_NaN());
    for (int j = 0; j < v.size(); ++j) {
      int best = 0;
      for (int c = 1; c < kNumClasses; ++c)
        if (votes[j][c] > votes[j][best]) best = c;
      if (votes[j][best] == 0) continue;
      v.label[j] = label4_from_sylva(std::uint16_t(best));
      if (const auto t = traversability_target(std::uint16_t(best))) v.target[j] = *t;
    }
  }
  return v;
}

}  // namespace sylva::learning
