#pragma once
// Free-space marking for one scan (D4.4 §4.2): rays walked voxel by voxel (3D DDA) and marked
// into bitmasks of 8^3 blocks that coincide with the VDB leaf nodes, one set of blocks per
// thread (docs/DECISIONS.md "Map"). A bit set twice costs nothing, so a voxel is updated at
// most once per scan whatever the number of rays through it, and OR-ing the threads' blocks
// gives the same result in any schedule: deterministic.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace sylva::map::detail {

// One 8x8x8 block; bit (y & 7) * 8 + (z & 7) of word x & 7 is the VDB leaf offset x*64 + y*8 + z.
struct Block {
  std::uint64_t free[8] = {};
  std::uint64_t hit[8] = {};
  std::uint32_t hit_begin = 0, hit_end = 0;  // this block's range in the scan's hit list
};

// Blocks over a scan's bounding box: a dense directory of block slots, storage only for the
// blocks a ray touches. Keys are relative to `base` (a multiple of 8 in absolute voxel keys).
class BlockMarks {
 public:
  void reset(const Eigen::Vector3i& base, const Eigen::Vector3i& blocks) {
    for (std::uint32_t id : ids_) dir_[id] = 0;
    pool_.clear();
    ids_.clear();
    base_ = base;
    ny_ = std::uint32_t(blocks.y());
    nz_ = std::uint32_t(blocks.z());
    const std::size_t n = std::size_t(blocks.x()) * ny_ * nz_;
    if (dir_.size() != n) dir_.assign(n, 0);
    last_ = ~0u;
    current_ = nullptr;
  }

  std::uint32_t block_index(int rx, int ry, int rz) const {
    return (std::uint32_t(rx >> 3) * ny_ + std::uint32_t(ry >> 3)) * nz_ + std::uint32_t(rz >> 3);
  }
  Block& block(std::uint32_t b) {
    std::uint32_t& slot = dir_[b];
    if (slot == 0) {
      pool_.emplace_back();
      ids_.push_back(b);
      slot = std::uint32_t(pool_.size());
      last_ = ~0u;  // pool_ may have moved
    }
    return pool_[slot - 1];
  }
  Block* find(std::uint32_t b) { return dir_[b] ? &pool_[dir_[b] - 1] : nullptr; }

  // Marks voxel (rx, ry, rz) (relative key) free.
  void mark(int rx, int ry, int rz) {
    const std::uint32_t b = block_index(rx, ry, rz);
    if (b != last_) {
      current_ = &block(b);
      last_ = b;
    }
    current_->free[rx & 7] |= std::uint64_t(1) << (((ry & 7) << 3) | (rz & 7));
  }

  const Eigen::Vector3i& base() const { return base_; }
  std::vector<Block>& blocks() { return pool_; }
  const std::vector<std::uint32_t>& ids() const { return ids_; }
  // Relative key of the first voxel of block b.
  Eigen::Vector3i block_origin(std::uint32_t b) const {
    return {int(b / (ny_ * nz_)) * 8, int((b / nz_) % ny_) * 8, int(b % nz_) * 8};
  }

 private:
  std::vector<std::uint32_t> dir_;  // 0 = no block, else pool index + 1
  std::vector<Block> pool_;
  std::vector<std::uint32_t> ids_;  // directory index of each pool block
  Eigen::Vector3i base_ = Eigen::Vector3i::Zero();
  std::uint32_t ny_ = 0, nz_ = 0;
  std::uint32_t last_ = ~0u;
  Block* current_ = nullptr;
};

// Voxel key of a coordinate as OctoMap computes it: floor(c * (1 / resolution)) in double.
inline int voxel_key(double c, double inv_resolution) { return int(std::floor(inv_resolution * c)); }

// The free voxels of the ray origin -> end: the origin's voxel and every voxel the segment
// enters before the end's voxel (excluded), none if both are in one voxel. The arithmetic is
// OctoMap's computeRayKeys (Amanatides & Woo with float direction and double step times) so
// that both maps carve the same voxels; keys are relative to `base`. D4.4 §4.2.
template <class Mark>
inline void cast_ray(const float o[3], const float e[3], const int ko[3], double resolution, double inv_resolution,
                     const Eigen::Vector3i& base, Mark&& mark) {
  const int ke[3] = {voxel_key(e[0], inv_resolution), voxel_key(e[1], inv_resolution),
                     voxel_key(e[2], inv_resolution)};
  if (ke[0] == ko[0] && ke[1] == ko[1] && ke[2] == ko[2]) return;
  int key[3] = {ko[0] - base.x(), ko[1] - base.y(), ko[2] - base.z()};
  const int end[3] = {ke[0] - base.x(), ke[1] - base.y(), ke[2] - base.z()};
  mark(key[0], key[1], key[2]);

  float d[3] = {e[0] - o[0], e[1] - o[1], e[2] - o[2]};
  const float length = float(std::sqrt(double(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])));
  for (float& x : d) x /= length;
  int step[3];
  double t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    step[i] = d[i] > 0.0f ? 1 : d[i] < 0.0f ? -1 : 0;
    if (step[i] != 0) {
      double border = (double(ko[i]) + 0.5) * resolution;
      border += float(step[i] * resolution * 0.5);
      t_max[i] = (border - double(o[i])) / double(d[i]);
      t_delta[i] = resolution / std::fabs(double(d[i]));
    } else {
      t_max[i] = t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  for (;;) {
    const int dim = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    key[dim] += step[dim];
    t_max[dim] += t_delta[dim];
    if (key[0] == end[0] && key[1] == end[1] && key[2] == end[2]) return;
    // Rounding can step past the end's voxel: stop once the ray leaves the segment.
    if (std::min(std::min(t_max[0], t_max[1]), t_max[2]) > double(length)) return;
    mark(key[0], key[1], key[2]);
  }
}

}  // namespace sylva::map::detail
