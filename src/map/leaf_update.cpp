// Occupancy updates per leaf (leaf_update.hpp): per 64-voxel word with SSE2 and a lane-mask
// table (the scalar path: SSE2 is part of x86-64), per 16 voxels with AVX2 lane masks made from
// the bits, or per 32 voxels with AVX-512 BW masked adds (chosen at run time).
#include "leaf_update.hpp"

#include <algorithm>
#include <bit>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace sylva::map::detail {

namespace {

struct LaneMasks {
  std::int16_t lanes[256][8];
  constexpr LaneMasks() : lanes() {
    for (int b = 0; b < 256; ++b)
      for (int j = 0; j < 8; ++j) lanes[b][j] = std::int16_t((b >> j) & 1 ? -1 : 0);
  }
};
constexpr LaneMasks kLaneMasks;

void update_word(std::int16_t* v, std::uint64_t free, std::uint64_t hit, const OccupancyUpdate& u) {
#if defined(__SSE2__)
  const __m128i vm = _mm_set1_epi16(u.miss), vh = _mm_set1_epi16(u.hit);
  const __m128i vlo = _mm_set1_epi16(u.lo), vhi = _mm_set1_epi16(u.hi);
  for (int k = 0; k < 8; ++k) {
    const unsigned fb = unsigned(free >> (8 * k)) & 255u, hb = unsigned(hit >> (8 * k)) & 255u;
    if (!(fb | hb)) continue;
    const __m128i mf = _mm_loadu_si128(reinterpret_cast<const __m128i*>(kLaneMasks.lanes[fb]));
    const __m128i mh = _mm_loadu_si128(reinterpret_cast<const __m128i*>(kLaneMasks.lanes[hb]));
    const __m128i d = _mm_or_si128(_mm_and_si128(mf, vm), _mm_and_si128(mh, vh));
    __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(v + 8 * k));
    x = _mm_min_epi16(_mm_max_epi16(_mm_add_epi16(x, d), vlo), vhi);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(v + 8 * k), x);
  }
#else
  for (std::uint64_t b = free; b; b &= b - 1) {
    std::int16_t& x = v[std::countr_zero(b)];
    x = std::int16_t(std::max(int(x) + u.miss, int(u.lo)));
  }
  for (std::uint64_t b = hit; b; b &= b - 1) {
    std::int16_t& x = v[std::countr_zero(b)];
    x = std::int16_t(std::min(int(x) + u.hit, int(u.hi)));
  }
#endif
}

#if defined(__x86_64__)
__attribute__((target("avx512f,avx512bw,popcnt")))
std::size_t update_leaf_avx512(std::int16_t* v, const std::uint64_t free[8], const std::uint64_t hit[8],
                               const OccupancyUpdate& u) {
  const __m512i vm = _mm512_set1_epi16(u.miss), vh = _mm512_set1_epi16(u.hit);
  const __m512i vlo = _mm512_set1_epi16(u.lo), vhi = _mm512_set1_epi16(u.hi);
  std::size_t frees = 0;
  for (int w = 0; w < 8; ++w) {
    frees += std::size_t(_mm_popcnt_u64(free[w]));
    for (int h = 0; h < 2; ++h) {
      const __mmask32 f = __mmask32(free[w] >> (32 * h)), k = __mmask32(hit[w] >> (32 * h));
      if (!(f | k)) continue;
      std::int16_t* p = v + 64 * w + 32 * h;
      __m512i x = _mm512_loadu_si512(p);
      x = _mm512_mask_add_epi16(x, f, x, vm);
      x = _mm512_mask_add_epi16(x, k, x, vh);
      _mm512_storeu_si512(p, _mm512_min_epi16(_mm512_max_epi16(x, vlo), vhi));
    }
  }
  return frees;
}

// The 16 bits of a half word as 16 int16 lane masks: broadcast, AND with each lane's bit, compare.
__attribute__((target("avx2"))) inline __m256i lane_masks16(unsigned bits, __m256i lane_bit) {
  const __m256i b = _mm256_set1_epi16(std::int16_t(bits));
  return _mm256_cmpeq_epi16(_mm256_and_si256(b, lane_bit), lane_bit);
}

__attribute__((target("avx2,popcnt")))
std::size_t update_leaf_avx2(std::int16_t* v, const std::uint64_t free[8], const std::uint64_t hit[8],
                             const OccupancyUpdate& u) {
  const __m256i vm = _mm256_set1_epi16(u.miss), vh = _mm256_set1_epi16(u.hit);
  const __m256i vlo = _mm256_set1_epi16(u.lo), vhi = _mm256_set1_epi16(u.hi);
  const __m256i lane_bit = _mm256_setr_epi16(1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192,
                                             16384, std::int16_t(-32768));
  std::size_t frees = 0;
  for (int w = 0; w < 8; ++w) {
    frees += std::size_t(_mm_popcnt_u64(free[w]));
    for (int q = 0; q < 4; ++q) {
      const unsigned f = unsigned(free[w] >> (16 * q)) & 0xFFFFu, k = unsigned(hit[w] >> (16 * q)) & 0xFFFFu;
      if (!(f | k)) continue;
      std::int16_t* p = v + 64 * w + 16 * q;
      const __m256i d = _mm256_or_si256(_mm256_and_si256(lane_masks16(f, lane_bit), vm),
                                        _mm256_and_si256(lane_masks16(k, lane_bit), vh));
      __m256i x = _mm256_add_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)), d);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), _mm256_min_epi16(_mm256_max_epi16(x, vlo), vhi));
    }
  }
  return frees;
}
#endif

}  // namespace

std::size_t update_leaf(std::int16_t* v, const std::uint64_t free[8], const std::uint64_t hit[8],
                        const OccupancyUpdate& u, SimdPath path) {
#if defined(__x86_64__)
  if (path == SimdPath::Avx512) return update_leaf_avx512(v, free, hit, u);
  if (path == SimdPath::Avx2) return update_leaf_avx2(v, free, hit, u);
#endif
  (void)path;
  std::size_t frees = 0;
  for (int w = 0; w < 8; ++w) {
    frees += std::size_t(std::popcount(free[w]));
    update_word(v + 64 * w, free[w], hit[w], u);
  }
  return frees;
}

}  // namespace sylva::map::detail
