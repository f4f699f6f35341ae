#pragma once
// The occupancy updates of one scan on one 8^3 leaf (D4.4 §4.2): v += miss where a ray marked the
// voxel free, v += hit where a point fell (the two sets are disjoint: a hit beats a miss), clamped
// to [lo, hi]. Clamping every lane is exact: untouched values already lie within [lo, hi], and a
// miss cannot exceed hi nor a hit fall below lo.
#include <cstddef>
#include <cstdint>

#include "sylva/map/simd.hpp"

namespace sylva::map::detail {

struct OccupancyUpdate {
  std::int16_t miss = 0, hit = 0, lo = 0, hi = 0;  // fixed-point log-odds
};

// v: the leaf's 512 values in VDB order; free and hit: 8 words of 64 voxel bits (word x, bit
// y * 8 + z). Returns the number of free updates. AVX-512 BW, AVX2 or SSE2 / scalar by `path`
// (which the CPU must run, simd_supported()); the same values.
std::size_t update_leaf(std::int16_t* v, const std::uint64_t free[8], const std::uint64_t hit[8],
                        const OccupancyUpdate& u, SimdPath path);

}  // namespace sylva::map::detail
