// The ray walk of ray_marks.hpp on 8 rays at once with AVX-512 (D4.4 §4.2 free space). Lanes
// step in lock-step; a lane whose ray ends takes the next ray of the batch (expand-load), so
// lanes stay busy whatever the ray lengths. The double comparisons and sums are the scalar
// walk's, lane by lane, so both mark the same voxels (tests/map: SimdPaths). Compiled for
// AVX-512 per function and chosen at run time (sylva/map/simd.hpp); ray_avx2.cpp is the AVX2 twin.
#include <algorithm>
#include <bit>

#if defined(__x86_64__)
#include <immintrin.h>
// GCC 12 flags _mm512_undefined_pd() inside _mm512_min_pd (a false positive).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "ray_batch.hpp"

namespace sylva::map::detail {

#if defined(__x86_64__)

__attribute__((target("avx512f,avx512vl,avx512dq,avx512bw,bmi,bmi2,popcnt")))
std::size_t walk_rays_avx512(BlockMarks& m, const RayBatch& b) {
  const std::size_t n = b.size();
  // Lane state: step times, their increments and the segment length (double), voxel, end voxel
  // and step direction (int32, relative keys) per axis.
  __m512d t[3], dt[3], len = _mm512_setzero_pd();
  __m256i k[3], e[3], step[3];
  for (int a = 0; a < 3; ++a) t[a] = dt[a] = len, k[a] = e[a] = step[a] = _mm256_setzero_si256();
  const __m256i stride_x = _mm256_set1_epi32(int(m.stride_x())), stride_y = _mm256_set1_epi32(int(m.stride_y()));
  const __m256i seven = _mm256_set1_epi32(7);
  alignas(32) std::uint32_t block[8];
  alignas(64) std::uint64_t bits[8];
  unsigned active = 0, first = 0;
  std::size_t next = 0, steps = 0;
  for (;;) {
    const unsigned idle = ~active & 0xFFu;
    if (idle && next < n) {  // idle lanes take the next rays
      const unsigned take = unsigned(std::min<std::size_t>(std::size_t(std::popcount(idle)), n - next));
      const __mmask8 fill = __mmask8(_pdep_u32((1u << take) - 1u, idle));
      for (int a = 0; a < 3; ++a) {
        t[a] = _mm512_mask_expandloadu_pd(t[a], fill, b.t[a].data() + next);
        dt[a] = _mm512_mask_expandloadu_pd(dt[a], fill, b.dt[a].data() + next);
        k[a] = _mm256_mask_expandloadu_epi32(k[a], fill, b.k[a].data() + next);
        e[a] = _mm256_mask_expandloadu_epi32(e[a], fill, b.e[a].data() + next);
        step[a] = _mm256_mask_expandloadu_epi32(step[a], fill, b.step[a].data() + next);
      }
      len = _mm512_mask_expandloadu_pd(len, fill, b.length.data() + next);
      next += take;
      active |= fill;
      first |= fill;
    }
    if (!active) break;
    steps += unsigned(std::popcount(active));
    // Exit axis with OctoMap's tie-breaking (walk_ray); the exit time is the smallest of the three.
    const unsigned lt_xy = _mm512_cmp_pd_mask(t[0], t[1], _CMP_LT_OQ), lt_xz = _mm512_cmp_pd_mask(t[0], t[2], _CMP_LT_OQ),
                   lt_yz = _mm512_cmp_pd_mask(t[1], t[2], _CMP_LT_OQ);
    const unsigned ax = lt_xy & lt_xz, ay = ~lt_xy & lt_yz & 0xFFu;
    const __mmask8 axis[3] = {__mmask8(ax), __mmask8(ay), __mmask8(~(ax | ay))};
    const __m512d t_exit = _mm512_min_pd(t[0], _mm512_min_pd(t[1], t[2]));
    const unsigned stop = ~first & unsigned(_mm512_cmp_pd_mask(t_exit, len, _CMP_GT_OQ));
    first = 0;
    const unsigned mark = active & ~stop;
    // Block index and leaf offset of each lane's voxel (BlockMarks::block_index, VDB leaf order).
    const __m256i bi = _mm256_add_epi32(
        _mm256_add_epi32(_mm256_mullo_epi32(_mm256_srli_epi32(k[0], 3), stride_x),
                         _mm256_mullo_epi32(_mm256_srli_epi32(k[1], 3), stride_y)),
        _mm256_srli_epi32(k[2], 3));
    const __m256i off = _mm256_or_si256(_mm256_or_si256(_mm256_slli_epi32(_mm256_and_si256(k[0], seven), 6),
                                                        _mm256_slli_epi32(_mm256_and_si256(k[1], seven), 3)),
                                        _mm256_and_si256(k[2], seven));
    // Pool slots of the lanes' blocks by one gather; blocks not yet allocated (rare) first.
    const __m256i zero = _mm256_setzero_si256();
    __m256i slot = _mm256_mmask_i32gather_epi32(zero, __mmask8(mark), bi, m.directory(), 4);
    if (const unsigned missing = mark & unsigned(_mm256_cmpeq_epi32_mask(slot, zero))) {
      _mm256_store_si256(reinterpret_cast<__m256i*>(block), bi);
      for (unsigned mm = missing; mm; mm &= mm - 1) m.index(block[std::countr_zero(mm)]);
      slot = _mm256_mmask_i32gather_epi32(zero, __mmask8(mark), bi, m.directory(), 4);
    }
    // Word (pool index * 8 + x & 7) and bit of each lane, then one OR per lane.
    const __m256i word = _mm256_add_epi32(_mm256_slli_epi32(_mm256_sub_epi32(slot, _mm256_set1_epi32(1)), 3),
                                          _mm256_srli_epi32(off, 6));
    _mm256_store_si256(reinterpret_cast<__m256i*>(block), word);
    _mm512_store_si512(bits, _mm512_sllv_epi64(_mm512_set1_epi64(1),
                                               _mm512_cvtepu32_epi64(_mm256_and_si256(off, _mm256_set1_epi32(63)))));
    std::uint64_t* words = m.pool_words();
    for (unsigned mm = mark; mm; mm &= mm - 1) {
      const int i = std::countr_zero(mm);
      words[block[i]] |= bits[i];
    }
    unsigned at_end = 0xFFu;
    for (int a = 0; a < 3; ++a) {
      t[a] = _mm512_mask_add_pd(t[a], axis[a], t[a], dt[a]);
      k[a] = _mm256_mask_add_epi32(k[a], axis[a], k[a], step[a]);
      at_end &= _mm256_cmpeq_epi32_mask(k[a], e[a]);
    }
    active &= ~(stop | at_end);  // the end's voxel is not free
  }
  return steps;
}
#else

std::size_t walk_rays_avx512(BlockMarks& m, const RayBatch& b) { return walk_rays_scalar(m, b); }

#endif

}  // namespace sylva::map::detail
