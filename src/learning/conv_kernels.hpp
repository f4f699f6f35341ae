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

}  // namespace sylva::learning
