#include "conv_kernels.hpp"

#include <algorithm>

#include <tbb/parallel_for.h>

namespace sylva::learning {
namespace {

// 8-wide vectors (GCC vector extensions): one AVX2 register, half an AVX-512 one (Zen 4 runs a
// 512-bit FMA as two 256-bit halves, so nothing is lost); all widths used are multiples of 8.
typedef float v8 __attribute__((vector_size(32)));
typedef float v8u __attribute__((vector_size(32), aligned(4)));  // unaligned loads/stores

// acc[j] += x[ci] * w[ci] over ci = j mod NA: NA x V independent FMA chains hide the FMA latency
// (a single chain of a 16-wide row waits ~4 cycles per input channel).
template <int V, int NA>
[[gnu::always_inline]] inline void accumulate(const float* x, int n, const float* w, v8 (&acc)[NA][V]) {
  int ci = 0;
  for (; ci + NA <= n; ci += NA)
    for (int j = 0; j < NA; ++j) {
      const v8 a = v8{} + x[ci + j];
      const float* wr = w + std::size_t(ci + j) * V * 8;
      for (int v = 0; v < V; ++v) acc[j][v] += a * *reinterpret_cast<const v8u*>(wr + 8 * v);
    }
  for (; ci < n; ++ci) {
    const v8 a = v8{} + x[ci];
    const float* wr = w + std::size_t(ci) * V * 8;
    for (int v = 0; v < V; ++v) acc[0][v] += a * *reinterpret_cast<const v8u*>(wr + 8 * v);
  }
}

// One tile of output rows with a compile-time width C = 8 V: the accumulators stay in registers.
template <int V>
[[gnu::always_inline]] inline void rows_fixed(const FusedConv& c, int r0, int r1) {
  constexpr int NA = V >= 8 ? 1 : V >= 4 ? 2 : V == 3 ? 3 : V == 2 ? 4 : 8;  // ~8 chains
  const int cin = c.ca + c.cb;
  for (int r = r0; r < r1; ++r) {
    v8 acc[NA][V] = {};
    if (c.bias)
      for (int v = 0; v < V; ++v) acc[0][v] = *reinterpret_cast<const v8u*>(c.bias + 8 * v);
    const std::int32_t* t = c.table + std::size_t(r) * c.K;
    for (int k = 0; k < c.K; ++k) {
      if (t[k] < 0) continue;
      const float* wk = c.w + std::size_t(k) * cin * V * 8;
      accumulate<V, NA>(c.xa + std::size_t(t[k]) * c.ca, c.ca, wk, acc);
      if (c.cb) accumulate<V, NA>(c.xb + std::size_t(t[k]) * c.cb, c.cb, wk + std::size_t(c.ca) * V * 8, acc);
    }
    float* o = c.out + std::size_t(r) * V * 8;
    for (int v = 0; v < V; ++v) {
      v8 s = acc[0][v];
      for (int j = 1; j < NA; ++j) s += acc[j][v];
      if (c.relu) s = s > 0 ? s : v8{};
      *reinterpret_cast<v8u*>(o + 8 * v) = s;
    }
  }
}

[[gnu::always_inline]] inline void rows_any(const FusedConv& c, int r0, int r1) {
  const int cin = c.ca + c.cb, cout = c.cout;
  for (int r = r0; r < r1; ++r) {
    float* acc = c.out + std::size_t(r) * cout;
    if (c.bias) std::copy(c.bias, c.bias + cout, acc);
    else std::fill(acc, acc + cout, 0.f);
    const std::int32_t* t = c.table + std::size_t(r) * c.K;
    for (int k = 0; k < c.K; ++k) {
      if (t[k] < 0) continue;
      const float* wk = c.w + std::size_t(k) * cin * cout;
      for (int ci = 0; ci < cin; ++ci) {
        const float a = ci < c.ca ? c.xa[std::size_t(t[k]) * c.ca + ci] : c.xb[std::size_t(t[k]) * c.cb + ci - c.ca];
        const float* wr = wk + std::size_t(ci) * cout;
        for (int co = 0; co < cout; ++co) acc[co] += a * wr[co];
      }
    }
    if (c.relu)
      for (int co = 0; co < cout; ++co) acc[co] = std::max(acc[co], 0.f);
  }
}

// Runtime dispatch: an AVX-512 and an AVX2 clone beside the portable baseline.
[[gnu::target_clones("default", "avx2", "arch=x86-64-v4")]]
void rows_tile(const FusedConv& c, int r0, int r1) {
  switch (c.cout) {
    case 8: return rows_fixed<1>(c, r0, r1);
    case 16: return rows_fixed<2>(c, r0, r1);
    case 24: return rows_fixed<3>(c, r0, r1);
    case 32: return rows_fixed<4>(c, r0, r1);
    case 48: return rows_fixed<6>(c, r0, r1);
    case 64: return rows_fixed<8>(c, r0, r1);
    default: return rows_any(c, r0, r1);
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

void fused_conv(const FusedConv& c) {
  tbb::parallel_for(tbb::blocked_range<int>(0, c.rows, 256),
                    [&](const tbb::blocked_range<int>& r) { rows_tile(c, r.begin(), r.end()); });
}

void gather_gemm(const float* x, int cin, const float* w, int cout, const std::int32_t* table, int rows, int K,
                 float* out) {
  FusedConv c;
  c.xa = x, c.ca = cin, c.w = w, c.cout = cout, c.table = table, c.rows = rows, c.K = K, c.out = out;
  fused_conv(c);
}

void weight_grad(const float* x, int cin, const float* g, int cout, const std::int32_t* table, int rows, int K,
                 float* dw) {
  tbb::parallel_for(0, K, [&](int k) { weight_grad_offset(x, cin, g, cout, table, rows, K, k, dw + std::size_t(k) * cin * cout); });
}

}  // namespace sylva::learning
