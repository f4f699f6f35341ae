#pragma once
// Fused output-stationary gather-GEMM-scatter over a kernel map (D4.4 §3; docs/performance-notes.md):
// each output row accumulates W[k]^T x[nbr[o, k]] over its offsets in registers and is written
// once, so no scatter and no atomics; TBB over tiles of rows. Torch-free (raw float arrays).
#include <cstdint>

namespace sylva::learning {

// out[r, :] = sum_k x[table[r * K + k], :] @ w[k]  for r < rows; w is K x cin x cout, row-major.
void gather_gemm(const float* x, int cin, const float* w, int cout, const std::int32_t* table, int rows, int K,
                 float* out);

// dw[k] = sum_r x[table[r * K + k], :]^T g[r, :]  (dw is K x cin x cout, overwritten).
void weight_grad(const float* x, int cin, const float* g, int cout, const std::int32_t* table, int rows, int K,
                 float* dw);

}  // namespace sylva::learning
