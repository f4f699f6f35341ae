#pragma once
// Eval-mode MinkUNet without libtorch ops (docs/performance-notes.md): batch norm folded into each
// convolution (w' = w g / sqrt(v + eps), b' = beta - mu g / sqrt(v + eps)), bias and ReLU fused into
// the conv kernel, the skip concatenation read as two sources, the MLP head as 1x1 convolutions,
// activations in buffers kept between scans. Same function as MinkUNetImpl::forward in eval().
#include <vector>

#include "kernel_map.hpp"
#include "network.hpp"

namespace sylva::learning {

struct FoldedConv {
  int K = 0, cin = 0, cout = 0;
  std::vector<float> w, b;  // K x cin x cout, cout
};

struct FoldedNet {
  FoldedConv stem0, stem1, head0, head1;
  std::vector<FoldedConv> down, enc, up, dec;
};
FoldedNet fold(MinkUNetImpl& net);

struct InferenceBuffers {
  std::vector<std::vector<float>> skip;
  std::vector<float> t0, t1;
  std::vector<std::int32_t> identity;  // the head's 1x1 "kernel map"
};

// feats: level-0 rows x kInFeatures -> out: rows x net.head1.cout (1 + kNumLabels padded with zeros
// to 8), column 0 the traversability logit, 1..kNumLabels the class logits.
void infer(const FoldedNet& net, const float* feats, const Pyramid& p, InferenceBuffers& buf, std::vector<float>& out);

}  // namespace sylva::learning
