#pragma once
// Sparse tensor coordinates and kernel maps (D4.4 §3, MinkUNet on sparse voxels).
// A KernelMap relates input rows to output rows per kernel offset k:
// nbr[o * K + k] = input row feeding output o through offset k (-1 if none), and its transpose
// nbr_t[i * K + k] = the output fed by input i through k. A convolution reads nbr, its input
// gradient reads nbr_t; a transposed convolution swaps the two (decoder reuses encoder maps).
#include <cstdint>
#include <vector>

#include "sylva/learning/coord_hash.hpp"

namespace sylva::learning {

struct KernelMap {
  int n_in = 0, n_out = 0, K = 0;
  std::vector<std::int32_t> nbr, nbr_t;
};

// Voxel coordinates at one scale (units of that scale's voxel), with their hash.
struct Level {
  std::vector<int> coords;  // x y z per row
  CoordHash table;
  int size() const { return int(coords.size() / 3); }
};

// Floor division by 2 (correct for negative coordinates).
inline int floor_half(int c) { return c >> 1; }

// Unique coordinates (first-seen order) and, per input, its row. Fills level.table.
Level make_level(const std::vector<int>& coords, std::vector<std::int32_t>* row_of_input);

// 3x3x3 submanifold map (output coords = input coords), offsets k = ((dx+1)*3+(dy+1))*3+(dz+1).
KernelMap submanifold_map(const Level& level);
// Kernel 2, stride 2 map fine -> coarse, offsets k = (x&1)*4 + (y&1)*2 + (z&1); fills `coarse`.
KernelMap downsample_map(const Level& fine, Level* coarse);

// A scan's pyramid: levels 0..L-1, a submanifold map per level and a down map per step (cached
// and reused by the decoder's transposed convolutions).
struct Pyramid {
  std::vector<Level> levels;
  std::vector<KernelMap> sub, down;  // sub[l], down[l]: l -> l+1
};
Pyramid build_pyramid(const std::vector<int>& coords0, int num_levels);

}  // namespace sylva::learning
