#include "conv_kernels.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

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

namespace sylva::learning {
namespace {

constexpr int kMaxC = 128;  // widest layer a batch norm follows (48 in the shipped net)

// Per-channel sums over rows of f(r, c), two accumulators per channel, deterministic.
struct ChannelSums {
  std::array<double, 2 * kMaxC> s{};
};

template <class F>
ChannelSums channel_sums(int rows, int C, const F& f) {
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<int>(0, rows, 2048), ChannelSums{},
      [&](const tbb::blocked_range<int>& r, ChannelSums acc) {
        for (int i = r.begin(); i < r.end(); ++i) f(i, acc.s.data());
        return acc;
      },
      [C](ChannelSums a, const ChannelSums& b) {
        for (int c = 0; c < 2 * C; ++c) a.s[c] += b.s[c];
        return a;
      },
      tbb::simple_partitioner());
}

}  // namespace

void bn_relu_forward(const float* y, int rows, int C, const float* gamma, const float* beta, float eps, float* mean,
                     float* invstd, float* var_out, float* out) {
  if (C > kMaxC) throw std::invalid_argument("bn_relu_forward: too many channels");
  const ChannelSums s = channel_sums(rows, C, [&](int i, double* a) {
    const float* yi = y + std::size_t(i) * C;
    for (int c = 0; c < C; ++c) a[c] += yi[c], a[C + c] += double(yi[c]) * yi[c];
  });
  std::array<float, kMaxC> scale{}, shift{};
  for (int c = 0; c < C; ++c) {
    const double m = s.s[c] / rows, v = std::max(0.0, s.s[C + c] / rows - m * m);
    mean[c] = float(m), invstd[c] = float(1.0 / std::sqrt(v + eps));
    if (var_out) var_out[c] = float(v);
    scale[c] = gamma[c] * invstd[c], shift[c] = beta[c] - float(m) * scale[c];
  }
  tbb::parallel_for(tbb::blocked_range<int>(0, rows, 2048), [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i < r.end(); ++i) {
      const float* yi = y + std::size_t(i) * C;
      float* oi = out + std::size_t(i) * C;
      for (int c = 0; c < C; ++c) oi[c] = std::max(0.f, yi[c] * scale[c] + shift[c]);
    }
  });
}

void bn_relu_backward(const float* y, const float* out, const float* g_out, int rows, int C, const float* gamma,
                      const float* mean, const float* invstd, float* g_y, float* g_gamma, float* g_beta) {
  if (C > kMaxC) throw std::invalid_argument("bn_relu_backward: too many channels");
  // g_z = g_out where the ReLU passed; sums of g_z and g_z * xhat per channel.
  const ChannelSums s = channel_sums(rows, C, [&](int i, double* a) {
    const std::size_t o = std::size_t(i) * C;
    for (int c = 0; c < C; ++c)
      if (out[o + c] > 0) a[c] += g_out[o + c], a[C + c] += double(g_out[o + c]) * (y[o + c] - mean[c]) * invstd[c];
  });
  std::array<float, kMaxC> k1{}, k2{}, k3{};
  for (int c = 0; c < C; ++c) {
    g_beta[c] = float(s.s[c]), g_gamma[c] = float(s.s[C + c]);
    // g_y = gamma invstd (g_z - mean(g_z) - xhat mean(g_z xhat))
    k1[c] = gamma[c] * invstd[c];
    k2[c] = float(s.s[c] / rows);
    k3[c] = float(s.s[C + c] / rows) * invstd[c];
  }
  tbb::parallel_for(tbb::blocked_range<int>(0, rows, 2048), [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i < r.end(); ++i) {
      const std::size_t o = std::size_t(i) * C;
      for (int c = 0; c < C; ++c) {
        const float gz = out[o + c] > 0 ? g_out[o + c] : 0.f;
        g_y[o + c] = k1[c] * (gz - k2[c] - (y[o + c] - mean[c]) * k3[c]);
      }
    }
  });
}

}  // namespace sylva::learning
