#pragma once
// MinkUNet-style encoder-decoder (D4.4 §3, Fig. 4): 3x3x3 sparse convs, kernel-2 stride-2 down,
// transposed up with skip concatenation, an MLP head with a traversability logit and 4 class logits.
#include <torch/torch.h>

#include "sparse_conv.hpp"
#include "sylva/learning/config.hpp"

namespace sylva::learning {

struct MinkUNetImpl : torch::nn::Module {
  explicit MinkUNetImpl(const NetConfig& cfg);
  // feats: level-0 rows x in_features -> rows x (1 + 4): column 0 traversability logit.
  torch::Tensor forward(const torch::Tensor& feats, const Pyramid& p);
  int levels() const { return int(channels.size()); }
  std::vector<int> channels;
  ConvBlock stem0{nullptr}, stem1{nullptr};
  std::vector<ConvBlock> down, enc, up, dec;
  torch::nn::Linear head0{nullptr}, head1{nullptr};
};
TORCH_MODULE(MinkUNet);

std::int64_t parameter_count(torch::nn::Module& m);
// One line per parameter tensor and the total (`sylva train --summary`).
std::string summary(MinkUNet& net);

}  // namespace sylva::learning
