#pragma once
// Sparse convolution as a custom autograd function (D4.4 §3): forward, input gradient and weight
// gradient all run the fused kernels of conv_kernels.hpp over a cached KernelMap.
#include <torch/torch.h>

#include "kernel_map.hpp"

namespace sylva::learning {

// x: n_in x cin, w: K x cin x cout -> n_out x cout. transposed: maps n_out rows back to n_in rows
// through the same map (decoder up-sampling with the encoder's down map).
torch::Tensor sparse_conv(const torch::Tensor& x, const torch::Tensor& w, const KernelMap& map, bool transposed);

// Conv (no bias) + batch norm + ReLU, the network's building block. In training `fused` runs the
// three as one autograd node over the fused kernels (issue 20); false: plain torch ops.
struct ConvBlockImpl : torch::nn::Module {
  ConvBlockImpl(int cin, int cout, int K);
  torch::Tensor forward(const torch::Tensor& x, const KernelMap& map, bool transposed = false);
  torch::Tensor weight;
  bool fused = true;
  torch::nn::BatchNorm1d bn{nullptr};
};
TORCH_MODULE(ConvBlock);

}  // namespace sylva::learning
