#include "network.hpp"

#include <sstream>

namespace sylva::learning {

MinkUNetImpl::MinkUNetImpl(const NetConfig& cfg) : channels(cfg.channels) {
  const auto& c = channels;
  stem0 = register_module("stem0", ConvBlock(kInFeatures, c[0], 27));
  stem1 = register_module("stem1", ConvBlock(c[0], c[0], 27));
  for (std::size_t l = 1; l < c.size(); ++l) {
    down.push_back(register_module("down" + std::to_string(l), ConvBlock(c[l - 1], c[l - 1], 8)));
    enc.push_back(register_module("enc" + std::to_string(l), ConvBlock(c[l - 1], c[l], 27)));
  }
  for (int l = int(c.size()) - 2; l >= 0; --l) {
    up.push_back(register_module("up" + std::to_string(l), ConvBlock(c[l + 1], c[l], 8)));
    dec.push_back(register_module("dec" + std::to_string(l), ConvBlock(2 * c[l], c[l], 27)));
  }
  head0 = register_module("head0", torch::nn::Linear(c[0], cfg.head_width));
  head1 = register_module("head1", torch::nn::Linear(cfg.head_width, 1 + kNumLabels));
}

torch::Tensor MinkUNetImpl::forward(const torch::Tensor& feats, const Pyramid& p) {
  const int L = levels();
  std::vector<torch::Tensor> skip(L);
  torch::Tensor x = stem1->forward(stem0->forward(feats, p.sub[0]), p.sub[0]);
  skip[0] = x;
  for (int l = 1; l < L; ++l) {
    x = down[l - 1]->forward(x, p.down[l - 1]);
    x = enc[l - 1]->forward(x, p.sub[l]);
    skip[l] = x;
  }
  for (int j = 0, l = L - 2; l >= 0; ++j, --l) {
    x = up[j]->forward(x, p.down[l], /*transposed=*/true);
    x = dec[j]->forward(torch::cat({x, skip[l]}, 1), p.sub[l]);
  }
  return head1->forward(torch::relu(head0->forward(x)));
}

std::int64_t parameter_count(torch::nn::Module& m) {
  std::int64_t n = 0;
  for (const auto& t : m.parameters()) n += t.numel();
  return n;
}

std::string summary(MinkUNet& net) {
  std::ostringstream s;
  for (const auto& kv : net->named_parameters()) {
    s << kv.key() << " " << kv.value().sizes() << " " << kv.value().numel() << "\n";
  }
  s << "total parameters: " << parameter_count(*net) << "\n";
  return s.str();
}

}  // namespace sylva::learning
