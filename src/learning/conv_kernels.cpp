#include "conv_kernels.hpp"

#include <algorithm>
#include <cstring>

#include <tbb/parallel_for.h>

namespace sylva::learning {
namespace {

// One tile of output rows with a compile-time width: the accumulator stays in registers.
template <int C>
[[gnu::always_inline]] inline void rows_fixed(const float* x, int cin, const float* w, const std::int32_t* table,
                                              int r0, int r1, int K, float* out) {
  for (int r = r0; r < r1; ++r) {
    float acc[C] = {};
    const std::int32_t* t = table + std::size_t(r) * K;
    for (int k = 0; k < K; ++k) {
      if (t[k] < 0) continue;
      const float* xi = x + std::size_t(t[k]) * cin;
      const float* wk = w + std::size_t(k) * cin * C;
      for (int ci = 0; ci < cin; ++ci) {
        const float a = xi[ci];
        const float* wr = wk + ci * C;
        for (int co = 0; co < C; ++co) acc[co] += a * wr[co];
      }
    }
    std::memcpy(out + std::size_t(r) * C, acc, sizeof(acc));
  }
}

[[gnu::always_inline]] inline void rows_any(const float* x, int cin, const float* w, int cout,
                                            const std::int32_t* table, int r0, int r1, int K, float* out) {
  for (int r = r0; r < r1; ++r) {
    float* acc = out + std::size_t(r) * cout;
    std::fill(acc, acc + cout, 0.f);
    const std::int32_t* t = table + std::size_t(r) * K;
    for (int k = 0; k < K; ++k) {
      if (t[k] < 0) continue;
      const float* xi = x + std::size_t(t[k]) * cin;
      const float* wk = w + std::size_t(k) * cin * cout;
      for (int ci = 0; ci < cin; ++ci) {
        const float a = xi[ci];
        const float* wr = wk + std::size_t(ci) * cout;
        for (int co = 0; co < cout; ++co) acc[co] += a * wr[co];
      }
    }
  }
}

// Runtime dispatch: an AVX-512 and an AVX2 clone beside the portable baseline.
[[gnu::target_clones("default", "avx2", "arch=x86-64-v4")]]
void rows_tile(const float* x, int cin, const float* w, int cout, const std::int32_t* table, int r0, int r1, int K,
               float* out) {
  switch (cout) {
    case 8: return rows_fixed<8>(x, cin, w, table, r0, r1, K, out);
    case 16: return rows_fixed<16>(x, cin, w, table, r0, r1, K, out);
    case 24: return rows_fixed<24>(x, cin, w, table, r0, r1, K, out);
    case 32: return rows_fixed<32>(x, cin, w, table, r0, r1, K, out);
    case 48: return rows_fixed<48>(x, cin, w, table, r0, r1, K, out);
    case 64: return rows_fixed<64>(x, cin, w, table, r0, r1, K, out);
    default: return rows_any(x, cin, w, cout, table, r0, r1, K, out);
  }
}

[[gnu::target_clones("default", "avx2", "arch=x86-64-v4")]]
void weight_grad_offset(const float* x, int cin, const float* g, int cout, const std::int32_t* table, int rows, int K,
                        int k, float* dwk) {
  std::fill(dwk, dwk + std::size_t(cin) * cout, 0.f);
  for (int r = 0; r < rows; ++r) {
    const std::int32_t i = table[std::size_t(r) * K + k];
    if (i < 0) continue;
    const float* xi = x + std::size_t(i) * cin;
    const float* gr = g + std::size_t(r) * cout;
    for (int ci = 0; ci < cin; ++ci) {
      const float a = xi[ci];
      float* d = dwk + std::size_t(ci) * cout;
      for (int co = 0; co < cout; ++co) d[co] += a * gr[co];
    }
  }
}

}  // namespace

void gather_gemm(const float* x, int cin, const float* w, int cout, const std::int32_t* table, int rows, int K,
                 float* out) {
  tbb::parallel_for(tbb::blocked_range<int>(0, rows, 256), [&](const tbb::blocked_range<int>& r) {
    rows_tile(x, cin, w, cout, table, r.begin(), r.end(), K, out);
  });
}

void weight_grad(const float* x, int cin, const float* g, int cout, const std::int32_t* table, int rows, int K,
                 float* dw) {
  tbb::parallel_for(0, K, [&](int k) { weight_grad_offset(x, cin, g, cout, table, rows, K, k, dw + std::size_t(k) * cin * cout); });
}

}  // namespace sylva::learning
