// The ray walk of ray_marks.hpp on 8 rays at once with AVX2 (D4.4 §4.2 free space), for the CPUs
// without AVX-512 (Intel Core / NUC, AMD Zen 2-3; issue 22). The same lock-step walk as
// ray_avx512.cpp: 8 lanes (the doubles in two 4-wide halves, the int32 keys in one register),
// the scalar walk's double comparisons and sums lane by lane, so all paths mark the same voxels
// (tests/map: SimdPaths). AVX2 has no mask registers and no expand-load: the lane masks come
// from bit tables, and a lane whose ray ends is refilled through memory (a ray ends every ~25
// steps of 8 lanes on the bench scans, so this costs little). The pool slots are read per lane
// from the block directory, not gathered: vpgatherdd is slow on Zen 2-3.
#include <bit>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "ray_batch.hpp"

namespace sylva::map::detail {

#if defined(__x86_64__)

namespace {

// Lane masks of a 4-bit (doubles) or 8-bit (int32) lane set.
struct LaneMaskTables {
  alignas(32) std::int64_t d[16][4];
  alignas(32) std::int32_t i[256][8];
  constexpr LaneMaskTables() : d(), i() {
    for (int b = 0; b < 16; ++b)
      for (int j = 0; j < 4; ++j) d[b][j] = (b >> j) & 1 ? -1 : 0;
    for (int b = 0; b < 256; ++b)
      for (int j = 0; j < 8; ++j) i[b][j] = (b >> j) & 1 ? -1 : 0;
  }
};
constexpr LaneMaskTables kMasks;

// The 8 lanes' state in memory: the refill writes single lanes here, the walk loads registers.
struct alignas(32) Lanes {
  double t[3][8] = {}, dt[3][8] = {}, len[8] = {};
  std::int32_t k[3][8] = {}, e[3][8] = {}, step[3][8] = {};
  void take(int lane, const RayBatch& b, std::size_t r) {
    for (int a = 0; a < 3; ++a) {
      t[a][lane] = b.t[a][r], dt[a][lane] = b.dt[a][r];
      k[a][lane] = b.k[a][r], e[a][lane] = b.e[a][r], step[a][lane] = b.step[a][r];
    }
    len[lane] = b.length[r];
  }
  // The moving state (step times, voxels) out of the registers, everything back in.
  [[gnu::always_inline]] __attribute__((target("avx2"))) void store(const __m256d rt[3][2], const __m256i rk[3]) {
    for (int a = 0; a < 3; ++a) {
      _mm256_store_pd(t[a], rt[a][0]), _mm256_store_pd(t[a] + 4, rt[a][1]);
      _mm256_store_si256(reinterpret_cast<__m256i*>(k[a]), rk[a]);
    }
  }
  [[gnu::always_inline]] __attribute__((target("avx2"))) void load(__m256d rt[3][2], __m256d rdt[3][2], __m256d rlen[2], __m256i rk[3],
                                            __m256i re[3], __m256i rstep[3]) const {
    for (int a = 0; a < 3; ++a) {
      for (int h = 0; h < 2; ++h) rt[a][h] = _mm256_load_pd(t[a] + 4 * h), rdt[a][h] = _mm256_load_pd(dt[a] + 4 * h);
      rk[a] = _mm256_load_si256(reinterpret_cast<const __m256i*>(k[a]));
      re[a] = _mm256_load_si256(reinterpret_cast<const __m256i*>(e[a]));
      rstep[a] = _mm256_load_si256(reinterpret_cast<const __m256i*>(step[a]));
    }
    rlen[0] = _mm256_load_pd(len), rlen[1] = _mm256_load_pd(len + 4);
  }
};

[[gnu::always_inline]] __attribute__((target("avx2"))) inline unsigned lt_mask(const __m256d a[2], const __m256d b[2]) {
  return unsigned(_mm256_movemask_pd(_mm256_cmp_pd(a[0], b[0], _CMP_LT_OQ))) |
         unsigned(_mm256_movemask_pd(_mm256_cmp_pd(a[1], b[1], _CMP_LT_OQ))) << 4;
}

[[gnu::always_inline]] __attribute__((target("avx2"))) inline __m256d lanes_d(unsigned bits, int half) {
  return _mm256_load_pd(reinterpret_cast<const double*>(kMasks.d[(bits >> (4 * half)) & 15u]));
}

[[gnu::always_inline]] __attribute__((target("avx2"))) inline __m256i lanes_i(unsigned bits) {
  return _mm256_load_si256(reinterpret_cast<const __m256i*>(kMasks.i[bits & 255u]));
}

// ORs the bit of each lane in `mark` into its block word (BlockMarks::block_index, VDB leaf
// order), allocating blocks on first use (rare).
[[gnu::always_inline]] __attribute__((target("avx2,bmi,bmi2"))) inline void mark_lanes(BlockMarks& m, unsigned mark, const __m256i k[3],
                                                                const __m256i stride_x, const __m256i stride_y) {
  const __m256i seven = _mm256_set1_epi32(7);
  const __m256i bi = _mm256_add_epi32(
      _mm256_add_epi32(_mm256_mullo_epi32(_mm256_srli_epi32(k[0], 3), stride_x),
                       _mm256_mullo_epi32(_mm256_srli_epi32(k[1], 3), stride_y)),
      _mm256_srli_epi32(k[2], 3));
  const __m256i off = _mm256_or_si256(_mm256_or_si256(_mm256_slli_epi32(_mm256_and_si256(k[0], seven), 6),
                                                      _mm256_slli_epi32(_mm256_and_si256(k[1], seven), 3)),
                                      _mm256_and_si256(k[2], seven));
  alignas(32) std::uint32_t block[8], offset[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(block), bi);
  _mm256_store_si256(reinterpret_cast<__m256i*>(offset), off);
  const std::uint32_t* dir = m.directory();
  std::uint64_t* words = m.pool_words();
  for (unsigned mm = mark; mm; mm &= mm - 1) {
    const int i = std::countr_zero(mm);
    std::uint32_t slot = dir[block[i]];
    if (slot == 0) {
      slot = m.index(block[i]) + 1;
      words = m.pool_words();  // the pool may have moved
    }
    words[std::size_t(slot - 1) * 8 + (offset[i] >> 6)] |= std::uint64_t(1) << (offset[i] & 63);
  }
}

}  // namespace

__attribute__((target("avx2,bmi,bmi2,popcnt")))
std::size_t walk_rays_avx2(BlockMarks& m, const RayBatch& b) {
  const std::size_t n = b.size();
  Lanes s;
  __m256d t[3][2], dt[3][2], len[2];
  __m256i k[3], e[3], step[3];
  s.load(t, dt, len, k, e, step);
  const __m256i stride_x = _mm256_set1_epi32(int(m.stride_x())), stride_y = _mm256_set1_epi32(int(m.stride_y()));
  unsigned active = 0, first = 0;
  std::size_t next = 0, steps = 0;
  for (;;) {
    const unsigned idle = ~active & 0xFFu;
    if (idle && next < n) {  // idle lanes take the next rays, through memory
      s.store(t, k);
      for (unsigned mm = idle; mm && next < n; mm &= mm - 1, ++next) {
        const int i = std::countr_zero(mm);
        s.take(i, b, next);
        active |= 1u << i;
        first |= 1u << i;
      }
      s.load(t, dt, len, k, e, step);
    }
    if (!active) break;
    steps += unsigned(std::popcount(active));
    // Exit axis with OctoMap's tie-breaking (walk_ray); the exit time is the smallest of the three.
    const unsigned lt_xy = lt_mask(t[0], t[1]), lt_xz = lt_mask(t[0], t[2]), lt_yz = lt_mask(t[1], t[2]);
    const unsigned ax = lt_xy & lt_xz, ay = ~lt_xy & lt_yz & 0xFFu;
    const unsigned axis[3] = {ax, ay, ~(ax | ay) & 0xFFu};
    __m256d t_exit[2];
    for (int h = 0; h < 2; ++h) t_exit[h] = _mm256_min_pd(t[0][h], _mm256_min_pd(t[1][h], t[2][h]));
    const unsigned beyond = unsigned(_mm256_movemask_pd(_mm256_cmp_pd(t_exit[0], len[0], _CMP_GT_OQ))) |
                            unsigned(_mm256_movemask_pd(_mm256_cmp_pd(t_exit[1], len[1], _CMP_GT_OQ))) << 4;
    const unsigned stop = ~first & beyond;
    first = 0;
    mark_lanes(m, active & ~stop, k, stride_x, stride_y);
    // One step along the exit axis: t + (dt or 0.0), the scalar walk's sum.
    unsigned at_end = 0xFFu;
    for (int a = 0; a < 3; ++a) {
      for (int h = 0; h < 2; ++h) t[a][h] = _mm256_add_pd(t[a][h], _mm256_and_pd(dt[a][h], lanes_d(axis[a], h)));
      k[a] = _mm256_add_epi32(k[a], _mm256_and_si256(step[a], lanes_i(axis[a])));
      at_end &= unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(k[a], e[a]))));
    }
    active &= ~(stop | at_end);  // the end's voxel is not free
  }
  return steps;
}

#else

std::size_t walk_rays_avx2(BlockMarks& m, const RayBatch& b) { return walk_rays_scalar(m, b); }

#endif

}  // namespace sylva::map::detail
