#include "voxelize.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <tbb/parallel_for.h>

#include "sylva/core/classes.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/key_table.hpp"
#include "sylva/core/voxel_key.hpp"
#include "sylva/learning/labels.hpp"

namespace sylva::learning {
namespace {

constexpr std::uint64_t kOut = ~std::uint64_t(0);  // outside the range gate

bool ground_input(const NetConfig& cfg) {
  if (cfg.input == "ground") return true;
  if (cfg.input == "sensor") return false;
  throw Error("network input must be ground or sensor", cfg.input);
}

// Range gate (distance from the sensor) and voxel keys, in parallel.
void gate_and_keys(const NetPoints& pts, const NetConfig& cfg, VoxelScan& v) {
  const std::size_t n = pts.xyz.size();
  const float inv = float(1.0 / cfg.voxel_size);
  v.keys.resize(n);
  v.in_gate.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const Eigen::Vector3f& p = pts.xyz[i];
      const float d = (p - pts.sensor).norm();
      v.in_gate[i] = d >= cfg.min_range && d <= cfg.max_range;
      v.keys[i] = v.in_gate[i] ? pack_key(int(std::floor(p.x() * inv)), int(std::floor(p.y() * inv)),
                                          int(std::floor(p.z() * inv)))
                               : kOut;
    }
  });
}

// Adds point p's features to f (see voxelize.hpp).
inline void add_features(bool ground, const Eigen::Vector3f& p, const NetPoints& pts, const GroundEstimate& g,
                         float* f) {
  f[0] += 1.f;
  if (ground) {
    f[1] += std::clamp(p.z() - g.at(p.x(), p.y()), -2.f, 10.f) / 2.f;
    f[2] += (p.head<2>() - pts.sensor.head<2>()).norm() / 20.f;
  } else {
    f[1] += (p.z() - pts.sensor.z()) / 2.f;
    f[2] += (p - pts.sensor).norm() / 20.f;
  }
}

// Per voxel the majority sylva class -> 4-class label and traversability target.
void majority_labels(const std::vector<std::array<std::uint16_t, kNumClasses>>& votes, VoxelScan& v) {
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

}  // namespace

void voxelize(const NetPoints& pts, const std::uint16_t* labels, const NetConfig& cfg, VoxelScan& v) {
  const bool ground = ground_input(cfg);
  const std::size_t n = pts.xyz.size();
  const float inv = float(1.0 / cfg.voxel_size);
  gate_and_keys(pts, cfg, v);
  if (ground) v.ground.build(pts.xyz, v.in_gate, pts.sensor);
  // The hash inserts (first-seen order, deterministic) stay serial.
  v.grid.coords.clear();
  v.grid.table.reset(n / 2);
  v.feats.clear();
  v.point_voxel.assign(n, -1);
  std::vector<int> count;
  count.reserve(n / 2);
  std::vector<std::array<std::uint16_t, kNumClasses>> votes;
  for (std::size_t i = 0; i < n; ++i) {
    if (v.keys[i] == kOut) continue;
    const Eigen::Vector3f& p = pts.xyz[i];
    const int row = v.grid.table.insert(v.keys[i], v.size());
    if (row == v.size()) {
      v.grid.coords.insert(v.grid.coords.end(),
                           {int(std::floor(p.x() * inv)), int(std::floor(p.y() * inv)), int(std::floor(p.z() * inv))});
      v.feats.insert(v.feats.end(), kInFeatures, 0.f);
      count.push_back(0);
      if (labels) votes.push_back({});
    }
    v.point_voxel[i] = row;
    add_features(ground, p, pts, v.ground, &v.feats[std::size_t(row) * kInFeatures]);
    ++count[row];
    if (labels && labels[i] < kNumClasses) ++votes[row][labels[i]];
  }
  for (int j = 0; j < v.size(); ++j)
    for (int f = 0; f < kInFeatures; ++f) v.feats[std::size_t(j) * kInFeatures + f] /= float(count[j]);
  v.label.clear();
  v.target.clear();
  if (labels) majority_labels(votes, v);
}

VoxelScan voxelize(const NetPoints& points, const std::uint16_t* labels, const NetConfig& cfg) {
  VoxelScan v;
  voxelize(points, labels, cfg, v);
  return v;
}

}  // namespace sylva::learning
