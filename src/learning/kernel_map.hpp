#pragma once
// Sparse tensor coordinates and kernel maps (D4.4 §3, MinkUNet on sparse voxels).
// A KernelMap relates input rows to output rows per kernel offset k:
// nbr[o * K + k] = input row feeding output o through offset k (-1 if none), and its transpose
// nbr_t[i * K + k] = the output fed by input i through k. A convolution reads nbr, its input
// gradient reads nbr_t; a transposed convolution swaps the two (decoder reuses encoder maps).
// Submanifold maps are symmetric (i feeds o through k iff o feeds i through K-1-k): they keep no
// nbr_t, the input gradient reads nbr with the kernel offsets reversed.
#include <cstdint>
#include <vector>

#include "sylva/core/key_table.hpp"
#include "sylva/core/voxel_key.hpp"

namespace sylva::learning {

struct KernelMap {
  int n_in = 0, n_out = 0, K = 0;
  bool symmetric = false;
  std::vector<std::int32_t> nbr, nbr_t;  // nbr_t empty when symmetric
};

// Voxel coordinates at one scale (units of that scale's voxel), with their hash.
struct Level {
  std::vector<int> coords;  // x y z per row
  KeyTable table;
  int size() const { return int(coords.size() / 3); }
};

// Floor division by 2 (correct for negative coordinates).
inline int floor_half(int c) { return c >> 1; }

// Unique coordinates (first-seen order) and, per input, its row. Fills level.table. The `out`
// forms reuse the buffers they are given (a scan's maps reuse the last scan's memory).
Level make_level(const std::vector<int>& coords, std::vector<std::int32_t>* row_of_input);
void make_level(const std::vector<int>& coords, Level& out, std::vector<std::int32_t>* row_of_input);

// 3x3x3 submanifold map (output coords = input coords), offsets k = ((dx+1)*3+(dy+1))*3+(dz+1).
KernelMap submanifold_map(const Level& level);
void submanifold_map(const Level& level, KernelMap& out);
// Kernel 2, stride 2 map fine -> coarse, offsets k = (x&1)*4 + (y&1)*2 + (z&1); fills `coarse`.
KernelMap downsample_map(const Level& fine, Level* coarse);
void downsample_map(const Level& fine, Level& coarse, KernelMap& out, std::vector<int>& scratch_coords,
                    std::vector<std::int32_t>& scratch_rows);

// A scan's pyramid: levels 0..L-1, a submanifold map per level and a down map per step (cached
// and reused by the decoder's transposed convolutions).
struct Pyramid {
  std::vector<Level> levels;
  std::vector<KernelMap> sub, down;  // sub[l], down[l]: l -> l+1
  std::vector<int> scratch_coords;
  std::vector<std::int32_t> scratch_rows;
};
Pyramid build_pyramid(const std::vector<int>& coords0, int num_levels);
// From an already unique level 0 (the voxelisation's hash): `level0` is swapped into p.levels[0]
// and comes back holding the previous scan's buffers, for reuse.
void build_pyramid(Level& level0, int num_levels, Pyramid& p);

}  // namespace sylva::learning
