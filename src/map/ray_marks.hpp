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

#include "sylva/core/voxel_key.hpp"

namespace sylva::map::detail {

// One 8x8x8 block of free marks, one cache line; bit (y & 7) * 8 + (z & 7) of word x & 7 is the
// VDB leaf offset x*64 + y*8 + z.
struct alignas(64) Block {
  std::uint64_t free[8] = {};
};
// The hit voxels of a block (same layout) and its range in the scan's list of hit voxels.
struct BlockHits {
  std::uint64_t hit[8] = {};
  std::uint32_t begin = 0, end = 0;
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
  }

  std::uint32_t block_index(int rx, int ry, int rz) const {
    return (std::uint32_t(rx >> 3) * ny_ + std::uint32_t(ry >> 3)) * nz_ + std::uint32_t(rz >> 3);
  }
  // Pool index of block b, allocated on first use.
  std::uint32_t index(std::uint32_t b) {
    std::uint32_t& slot = dir_[b];
    if (slot == 0) {
      pool_.emplace_back();
      ids_.push_back(b);
      slot = std::uint32_t(pool_.size());
    }
    return slot - 1;
  }
  Block& block(std::uint32_t b) { return pool_[index(b)]; }
  // Pool indices in directory (x-major spatial) order: leaf after neighbouring leaf.
  void spatial_order(std::vector<std::uint32_t>& out) const {
    out.clear();
    for (std::uint32_t slot : dir_)
      if (slot) out.push_back(slot - 1);
  }

  const Eigen::Vector3i& base() const { return base_; }
  std::uint32_t stride_x() const { return ny_ * nz_; }
  std::uint32_t stride_y() const { return nz_; }
  std::vector<Block>& blocks() { return pool_; }
  const std::vector<std::uint32_t>& ids() const { return ids_; }
  // Raw views for the SIMD walk: directory slots (0 = none, else pool index + 1) and the pool's
  // 64-bit words (valid until the next allocation).
  const std::uint32_t* directory() const { return dir_.data(); }
  std::uint64_t* pool_words() { return pool_.data()->free; }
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
};

// Voxel key of a coordinate as OctoMap computes it (core/voxel_key.hpp).
using sylva::voxel_coordinate;

// The DDA state of one ray at its origin's voxel, keys relative to the blocks' base. Shared by
// the scalar and the SIMD walks (ray_batch.hpp), so that both take the same steps.
struct RayStart {
  double t[3], dt[3], length;
  int k[3], e[3], step[3];
};

// Set-up of the ray o -> e (false: both in one voxel, nothing to mark). The arithmetic is
// OctoMap's computeRayKeys (Amanatides & Woo with a float direction, double step times), so that
// both maps carve the same voxels (D4.4 §4.2).
inline bool ray_start(const Eigen::Vector3i& base, const float o[3], const float e[3], const int ko[3],
                      double resolution, double inv_resolution, RayStart& r) {
  const int ke[3] = {voxel_coordinate(e[0], inv_resolution), voxel_coordinate(e[1], inv_resolution),
                     voxel_coordinate(e[2], inv_resolution)};
  if (ke[0] == ko[0] && ke[1] == ko[1] && ke[2] == ko[2]) return false;
  float d[3] = {e[0] - o[0], e[1] - o[1], e[2] - o[2]};
  r.length = double(float(std::sqrt(double(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]))));
  for (float& x : d) x /= float(r.length);
  for (int i = 0; i < 3; ++i) {
    r.step[i] = d[i] > 0.0f ? 1 : d[i] < 0.0f ? -1 : 0;
    if (r.step[i] != 0) {
      double border = (double(ko[i]) + 0.5) * resolution;
      border += float(r.step[i] * resolution * 0.5);
      r.t[i] = (border - double(o[i])) / double(d[i]);
      r.dt[i] = resolution / std::fabs(double(d[i]));
    } else {
      r.t[i] = r.dt[i] = std::numeric_limits<double>::max();
    }
    r.k[i] = ko[i] - base[i];
    r.e[i] = ke[i] - base[i];
  }
  return true;
}

// Marks the free voxels of a ray into `m`: the origin's voxel and every voxel the segment enters
// before the end's voxel (excluded), with OctoMap's tie-breaking and its stop when rounding steps
// past the end's voxel. The state stays in registers, and the block changes only when a step
// leaves the 8^3 block. Returns the number of voxels visited.
inline int walk_ray(BlockMarks& m, const RayStart& r) {
  double tx = r.t[0], ty = r.t[1], tz = r.t[2];
  const double dtx = r.dt[0], dty = r.dt[1], dtz = r.dt[2], length = r.length;
  int x = r.k[0], y = r.k[1], z = r.k[2];
  const int ex = r.e[0], ey = r.e[1], ez = r.e[2];
  int remaining = std::abs(ex - x) + std::abs(ey - y) + std::abs(ez - z);  // steps to the end's voxel
  std::uint32_t bi = m.block_index(x, y, z);
  const int sx = r.step[0], sy = r.step[1], sz = r.step[2];
  const std::int64_t bsx = sx * std::int64_t(m.stride_x()), bsy = sy * std::int64_t(m.stride_y()), bsz = sz;
  Block* blk = &m.block(bi);
  int lx = x & 7, ly = y & 7, lz = z & 7;
  // Bits of the current 64-voxel word (fixed x within the block) gather in a register and go to
  // memory when the ray leaves the word, not once per step.
  std::uint64_t* word = &blk->free[lx];
  std::uint64_t bits = 0;
  int bit = (ly << 3) | lz;
  bool origin = true;
  int steps = 0;
  for (;;) {
    ++steps;
    // The axis through which the ray leaves the current voxel, with OctoMap's tie-breaking,
    // selected without branches (the axis sequence of a ray defeats branch prediction); a voxel
    // the ray leaves beyond the segment's length is past the end: stop (rounding only).
    const bool ax = (tx < ty) & (tx < tz);
    const bool ay = !(tx < ty) & (ty < tz);
    const bool az = !ax & !ay;
    const double t_exit = ax ? tx : ay ? ty : tz;
    if (!origin && t_exit > length) break;
    origin = false;
    bits |= std::uint64_t(1) << bit;
    tx += ax ? dtx : 0.0;
    ty += ay ? dty : 0.0;
    tz += az ? dtz : 0.0;
    const int mx = ax ? sx : 0, my = ay ? sy : 0, mz = az ? sz : 0;
    x += mx, y += my, z += mz;
    lx += mx, ly += my, lz += mz;
    bit += 8 * my + mz;
    const bool leaves_block = (unsigned(lx) | unsigned(ly) | unsigned(lz)) > 7u;
    if (ax) {  // another word of the block
      *word |= bits;
      bits = 0;
    }
    if (--remaining == 0 && x == ex && y == ey && z == ez) break;  // the end's voxel is not free
    if (leaves_block) {
      bi = std::uint32_t(std::int64_t(bi) + (ax ? bsx : ay ? bsy : bsz));
      lx &= 7, ly &= 7, lz &= 7;
      bit = (ly << 3) | lz;
      *word |= bits;
      bits = 0;
      blk = &m.block(bi);
    }
    word = &blk->free[lx];
  }
  *word |= bits;
  return steps;  // voxels visited
}

}  // namespace sylva::map::detail
