#include "voxelize.hpp"

#include <array>
#include <cmath>
#include <limits>

#include <tbb/parallel_for.h>

#include "sylva/core/classes.hpp"
#include "sylva/core/key_table.hpp"
#include "sylva/core/voxel_key.hpp"
#include "sylva/learning/labels.hpp"

namespace sylva::learning {

void voxelize(const std::vector<Eigen::Vector3f>& points, const std::uint16_t* labels, const NetConfig& cfg,
              VoxelScan& v) {
  constexpr std::uint64_t kOut = ~std::uint64_t(0);  // outside the range gate
  const std::size_t n = points.size();
  const float inv = float(1.0 / cfg.voxel_size);
  // Keys in parallel; the hash inserts (first-seen order, deterministic) stay serial.
  v.keys.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const Eigen::Vector3f& p = points[i];
      const float d = p.norm();
      v.keys[i] = d >= cfg.min_range && d <= cfg.max_range
                      ? pack_key(int(std::floor(p.x() * inv)), int(std::floor(p.y() * inv)), int(std::floor(p.z() * inv)))
                      : kOut;
    }
  });
  v.grid.coords.clear();
  v.grid.table.reset(n / 2);
  v.feats.clear();
  v.point_voxel.assign(n, -1);
  std::vector<int> count;
  count.reserve(n / 2);
  std::vector<std::array<std::uint16_t, kNumClasses>> votes;
  for (std::size_t i = 0; i < n; ++i) {
    if (v.keys[i] == kOut) continue;
    const Eigen::Vector3f& p = points[i];
    const int row = v.grid.table.insert(v.keys[i], v.size());
    if (row == v.size()) {
      v.grid.coords.insert(v.grid.coords.end(),
                           {int(std::floor(p.x() * inv)), int(std::floor(p.y() * inv)), int(std::floor(p.z() * inv))});
      v.feats.insert(v.feats.end(), kInFeatures, 0.f);
      count.push_back(0);
      if (labels) votes.push_back({});
    }
    v.point_voxel[i] = row;
    float* f = &v.feats[std::size_t(row) * kInFeatures];
    f[0] += 1.f;
    f[1] += p.z() / 2.f;
    f[2] += p.norm() / 20.f;
    ++count[row];
    if (labels && labels[i] < kNumClasses) ++votes[row][labels[i]];
  }
  for (int j = 0; j < v.size(); ++j)
    for (int f = 0; f < kInFeatures; ++f) v.feats[std::size_t(j) * kInFeatures + f] /= float(count[j]);
  v.label.clear();
  v.target.clear();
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
}

VoxelScan voxelize(const std::vector<Eigen::Vector3f>& points, const std::uint16_t* labels, const NetConfig& cfg) {
  VoxelScan v;
  voxelize(points, labels, cfg, v);
  return v;
}

}  // namespace sylva::learning
