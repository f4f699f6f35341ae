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

// Voxel key of a coordinate as OctoMap computes it: floor(c * (1 / resolution)) in double.
inline int voxel_key(double c, double inv_resolution) { return int(std::floor(inv_resolution * c)); }

// Marks the free voxels of the ray o -> e into `m`: the origin's voxel and every voxel the
// segment enters before the end's voxel (excluded); none if both are in one voxel. The
// arithmetic is OctoMap's computeRayKeys (Amanatides & Woo with a float direction, double step
// times, the same tie-breaking and the same stop when rounding steps past the end's voxel), so
// that both maps carve the same voxels (D4.4 §4.2). The state stays in registers, and the block
// changes only when a step leaves the 8^3 block. Returns the number of voxels visited.
inline int cast_ray(BlockMarks& m, const float o[3], const float e[3], const int ko[3], double resolution,
                     double inv_resolution) {
  const int ke[3] = {voxel_key(e[0], inv_resolution), voxel_key(e[1], inv_resolution),
                     voxel_key(e[2], inv_resolution)};
  if (ke[0] == ko[0] && ke[1] == ko[1] && ke[2] == ko[2]) return 0;
  float d[3] = {e[0] - o[0], e[1] - o[1], e[2] - o[2]};
  const double length = double(float(std::sqrt(double(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]))));
  for (float& x : d) x /= float(length);
  int step[3];
  double t[3], dt[3];
  for (int i = 0; i < 3; ++i) {
    step[i] = d[i] > 0.0f ? 1 : d[i] < 0.0f ? -1 : 0;
    if (step[i] != 0) {
      double border = (double(ko[i]) + 0.5) * resolution;
      border += float(step[i] * resolution * 0.5);
      t[i] = (border - double(o[i])) / double(d[i]);
      dt[i] = resolution / std::fabs(double(d[i]));
    } else {
      t[i] = dt[i] = std::numeric_limits<double>::max();
    }
  }
  double tx = t[0], ty = t[1], tz = t[2];
  const double dtx = dt[0], dty = dt[1], dtz = dt[2];
  const Eigen::Vector3i& base = m.base();
  int x = ko[0] - base.x(), y = ko[1] - base.y(), z = ko[2] - base.z();
  const int ex = ke[0] - base.x(), ey = ke[1] - base.y(), ez = ke[2] - base.z();
  int remaining = std::abs(ex - x) + std::abs(ey - y) + std::abs(ez - z);  // steps to the end's voxel
  std::uint32_t bi = m.block_index(x, y, z);
  const std::int64_t bsx = step[0] * std::int64_t(m.stride_x()), bsy = step[1] * std::int64_t(m.stride_y()),
                     bsz = step[2];
  Block* blk = &m.block(bi);
  int lx = x & 7, ly = y & 7, lz = z & 7;
  // Bits of the current 64-voxel word (fixed x within the block) gather in a register and go to
  // memory when the ray leaves the word, not once per step.
  std::uint64_t* word = &blk->free[lx];
  std::uint64_t bits = 0;
  int bit = (ly << 3) | lz;
  const int sx = step[0], sy = step[1], sz = step[2];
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
