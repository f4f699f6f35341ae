#pragma once
// Fused output-stationary gather-GEMM-scatter over a kernel map (D4.4 §3; docs/performance-notes.md):
// each output row accumulates W[k]^T x[nbr[o, k]] over its offsets in registers and is written
// once, so no scatter and no atomics (deterministic); TBB over tiles of rows. Torch-free.
#include <cstdint>

namespace sylva::learning {

// One fused layer: out[r, :] = act(bias + sum_k [xa | xb][table[r * K + k], :] @ w[k]) for r < rows.
// The input row is the concatenation of xa (ca columns) and xb (cb columns, may be 0): the decoder's
// skip concatenation without a copy. w is K x (ca + cb) x cout row-major; bias may be null.
struct FusedConv {
  const float* xa = nullptr;
  int ca = 0;
  const float* xb = nullptr;
  int cb = 0;
  const float* w = nullptr;
  const float* bias = nullptr;
  int cout = 0;
  bool relu = false;
  const std::int32_t* table = nullptr;
  int rows = 0, K = 0;
  float* out = nullptr;
};
void fused_conv(const FusedConv& c);

// out[r, :] = sum_k x[table[r * K + k], :] @ w[k]  for r < rows; w is K x cin x cout, row-major.
void gather_gemm(const float* x, int cin, const float* w, int cout, const std::int32_t* table, int rows, int K,
                 float* out);

// dw[k] = sum_r x[table[r * K + k], :]^T g[r, :]  (dw is K x cin x cout, overwritten).
void weight_grad(const float* x, int cin, const float* g, int cout, const std::int32_t* table, int rows, int K,
                 float* dw);

// Batch norm with batch statistics fused with the ReLU after it (training, issue 20; inference folds
// the running statistics into the convolution instead). y, out: rows x C. Per channel mean and
// biased variance over the rows -> mean, invstd = 1 / sqrt(var + eps); var_out (optional) the
// biased variance; out = max(0, gamma (y - mean) invstd + beta). Deterministic sums.
void bn_relu_forward(const float* y, int rows, int C, const float* gamma, const float* beta, float eps, float* mean,
                     float* invstd, float* var_out, float* out);
// Gradients through the same: g_y (rows x C) from g_out with the ReLU mask out > 0, and the
// gradients of gamma and beta (C each).
void bn_relu_backward(const float* y, const float* out, const float* g_out, int rows, int C, const float* gamma,
                      const float* mean, const float* invstd, float* g_y, float* g_gamma, float* g_beta);

}  // namespace sylva::learning
