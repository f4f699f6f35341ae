#include "inference.hpp"

#include <cmath>
#include <numeric>

#include "conv_kernels.hpp"

namespace sylva::learning {
namespace {

FoldedConv fold_block(ConvBlockImpl& b) {
  torch::NoGradGuard no_grad;
  const torch::Tensor w = b.weight.detach();  // K x cin x cout
  const auto& bn = *b.bn;
  const torch::Tensor scale = bn.weight.detach() / torch::sqrt(bn.running_var + bn.options.eps());
  const torch::Tensor shift = bn.bias.detach() - bn.running_mean * scale;
  FoldedConv f;
  f.K = int(w.size(0)), f.cin = int(w.size(1)), f.cout = int(w.size(2));
  const torch::Tensor wf = (w * scale.view({1, 1, -1})).contiguous();
  f.w.assign(wf.data_ptr<float>(), wf.data_ptr<float>() + wf.numel());
  const torch::Tensor bf = shift.contiguous();
  f.b.assign(bf.data_ptr<float>(), bf.data_ptr<float>() + bf.numel());
  return f;
}

// A linear layer as a 1x1 convolution, outputs zero-padded to a multiple of 8 (the kernel's
// vector width: a 5-wide head would take the slow generic path).
FoldedConv fold_linear(torch::nn::LinearImpl& l) {
  torch::NoGradGuard no_grad;
  const torch::Tensor w = l.weight.detach().t();  // in x out
  const int pad = int((w.size(1) + 7) / 8 * 8 - w.size(1));
  const torch::Tensor wp = torch::constant_pad_nd(w, {0, pad}).contiguous();
  const torch::Tensor bp = torch::constant_pad_nd(l.bias.detach(), {0, pad}).contiguous();
  FoldedConv f;
  f.K = 1, f.cin = int(wp.size(0)), f.cout = int(wp.size(1));
  f.w.assign(wp.data_ptr<float>(), wp.data_ptr<float>() + wp.numel());
  f.b.assign(bp.data_ptr<float>(), bp.data_ptr<float>() + bp.numel());
  return f;
}

// out = relu?(conv([xa | xb])) over `table` (rows x K).
void apply(const FoldedConv& f, const float* xa, int ca, const float* xb, const std::int32_t* table, int rows,
           bool relu, std::vector<float>& out) {
  out.resize(std::size_t(rows) * f.cout);
  FusedConv c;
  c.xa = xa, c.ca = ca, c.xb = xb, c.cb = f.cin - ca;
  c.w = f.w.data(), c.bias = f.b.data(), c.cout = f.cout, c.relu = relu;
  c.table = table, c.rows = rows, c.K = f.K, c.out = out.data();
  if (rows > 0) fused_conv(c);
}

}  // namespace

FoldedNet fold(MinkUNetImpl& net) {
  FoldedNet f;
  f.stem0 = fold_block(*net.stem0);
  f.stem1 = fold_block(*net.stem1);
  for (auto& b : net.down) f.down.push_back(fold_block(*b));
  for (auto& b : net.enc) f.enc.push_back(fold_block(*b));
  for (auto& b : net.up) f.up.push_back(fold_block(*b));
  for (auto& b : net.dec) f.dec.push_back(fold_block(*b));
  f.head0 = fold_linear(*net.head0);
  f.head1 = fold_linear(*net.head1);
  return f;
}

void infer(const FoldedNet& net, const float* feats, const Pyramid& p, InferenceBuffers& buf, std::vector<float>& out) {
  const int L = int(p.levels.size());
  buf.skip.resize(L);
  const KernelMap& s0 = p.sub[0];
  apply(net.stem0, feats, net.stem0.cin, nullptr, s0.nbr.data(), s0.n_out, true, buf.t0);
  apply(net.stem1, buf.t0.data(), net.stem1.cin, nullptr, s0.nbr.data(), s0.n_out, true, buf.skip[0]);
  for (int l = 1; l < L; ++l) {
    const KernelMap& d = p.down[l - 1];
    apply(net.down[l - 1], buf.skip[l - 1].data(), net.down[l - 1].cin, nullptr, d.nbr.data(), d.n_out, true, buf.t0);
    const KernelMap& s = p.sub[l];
    apply(net.enc[l - 1], buf.t0.data(), net.enc[l - 1].cin, nullptr, s.nbr.data(), s.n_out, true, buf.skip[l]);
  }
  const std::vector<float>* x = &buf.skip[L - 1];
  for (int j = 0, l = L - 2; l >= 0; ++j, --l) {
    const KernelMap& d = p.down[l];  // transposed: coarse -> fine through the down map
    apply(net.up[j], x->data(), net.up[j].cin, nullptr, d.nbr_t.data(), d.n_in, true, buf.t0);
    const KernelMap& s = p.sub[l];
    apply(net.dec[j], buf.t0.data(), net.up[j].cout, buf.skip[l].data(), s.nbr.data(), s.n_out, true, buf.t1);
    x = &buf.t1;
  }
  const int rows = p.levels[0].size();
  if (int(buf.identity.size()) < rows) {
    buf.identity.resize(rows);
    std::iota(buf.identity.begin(), buf.identity.end(), 0);
  }
  apply(net.head0, x->data(), net.head0.cin, nullptr, buf.identity.data(), rows, true, buf.t0);
  apply(net.head1, buf.t0.data(), net.head1.cin, nullptr, buf.identity.data(), rows, false, out);
}

}  // namespace sylva::learning
