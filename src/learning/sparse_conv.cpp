#include "sparse_conv.hpp"

#include "conv_kernels.hpp"

namespace sylva::learning {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

const std::int32_t* fwd_table(const KernelMap& m, bool transposed) { return transposed ? m.nbr_t.data() : m.nbr.data(); }
const std::int32_t* bwd_table(const KernelMap& m, bool transposed) {
  return transposed || m.symmetric ? m.nbr.data() : m.nbr_t.data();
}
int fwd_rows(const KernelMap& m, bool transposed) { return transposed ? m.n_in : m.n_out; }
int bwd_rows(const KernelMap& m, bool transposed) { return transposed ? m.n_out : m.n_in; }

// Gradients of the convolution x (n_in x cin) * w -> rows x cout, given g (rows x cout): the fused
// kernel over the transposed table for x (a symmetric map is its own transpose with the offsets
// reversed: out(i, k) = nbr[i][K-1-k]), the per-offset outer products for w.
tensor_list conv_backward(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& g, const KernelMap& map,
                          bool transposed) {
  const int K = map.K, cin = int(w.size(1)), cout = int(w.size(2));
  torch::Tensor gx, gw;
  if (x.requires_grad()) {
    const torch::Tensor wt = (map.symmetric ? w.flip(0) : w).transpose(1, 2).contiguous();
    gx = torch::empty_like(x);
    if (x.size(0) > 0)
      gather_gemm(g.data_ptr<float>(), cout, wt.data_ptr<float>(), cin, bwd_table(map, transposed),
                  bwd_rows(map, transposed), K, gx.data_ptr<float>());
  }
  gw = torch::empty_like(w);
  weight_grad(x.data_ptr<float>(), cin, g.data_ptr<float>(), cout, fwd_table(map, transposed), fwd_rows(map, transposed),
              K, gw.data_ptr<float>());
  return {gx, gw};
}

torch::Tensor conv_forward(const torch::Tensor& x, const torch::Tensor& w, const KernelMap& map, bool transposed) {
  const int rows = fwd_rows(map, transposed), K = map.K;
  const int cin = int(w.size(1)), cout = int(w.size(2));
  torch::Tensor out = torch::empty({rows, cout}, x.options());
  if (rows > 0)
    gather_gemm(x.data_ptr<float>(), cin, w.data_ptr<float>(), cout, fwd_table(map, transposed), rows, K,
                out.data_ptr<float>());
  return out;
}

struct SparseConvFn : torch::autograd::Function<SparseConvFn> {
  static torch::Tensor forward(AutogradContext* ctx, torch::Tensor x, torch::Tensor w, const KernelMap* map,
                               bool transposed) {
    x = x.contiguous();
    w = w.contiguous();
    ctx->save_for_backward({x, w});
    ctx->saved_data["map"] = reinterpret_cast<std::int64_t>(map);
    ctx->saved_data["transposed"] = transposed;
    return conv_forward(x, w, *map, transposed);
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto* map = reinterpret_cast<const KernelMap*>(ctx->saved_data["map"].toInt());
    const tensor_list g = conv_backward(saved[0], saved[1], grads[0].contiguous(), *map,
                                        ctx->saved_data["transposed"].toBool());
    return {g[0], g[1], torch::Tensor(), torch::Tensor()};
  }
};

// Training block (issue 20): convolution, batch norm over the batch statistics and ReLU as one
// autograd node over the fused kernels (conv_kernels.hpp), instead of three torch ops (torch runs
// single-threaded here); the running statistics are updated as torch's BatchNorm1d does.
struct ConvBnReluFn : torch::autograd::Function<ConvBnReluFn> {
  static torch::Tensor forward(AutogradContext* ctx, torch::Tensor x, torch::Tensor w, torch::Tensor gamma,
                               torch::Tensor beta, const KernelMap* map, bool transposed, torch::Tensor running_mean,
                               torch::Tensor running_var, double momentum, double eps) {
    x = x.contiguous(), w = w.contiguous();
    const torch::Tensor y = conv_forward(x, w, *map, transposed);
    const int rows = int(y.size(0)), C = int(y.size(1));
    torch::Tensor mean = torch::empty({C}), invstd = torch::empty({C}), var = torch::empty({C});
    torch::Tensor out = torch::empty_like(y);
    const torch::Tensor g = gamma.contiguous(), b = beta.contiguous();
    bn_relu_forward(y.data_ptr<float>(), rows, C, g.data_ptr<float>(), b.data_ptr<float>(), float(eps),
                    mean.data_ptr<float>(), invstd.data_ptr<float>(), var.data_ptr<float>(), out.data_ptr<float>());
    {
      torch::NoGradGuard no_grad;
      running_mean.mul_(1 - momentum).add_(mean, momentum);
      running_var.mul_(1 - momentum).add_(var * (double(rows) / std::max(rows - 1, 1)), momentum);
    }
    ctx->save_for_backward({x, w, g, y, out, mean, invstd});
    ctx->saved_data["map"] = reinterpret_cast<std::int64_t>(map);
    ctx->saved_data["transposed"] = transposed;
    return out;
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const auto s = ctx->get_saved_variables();
    const torch::Tensor &x = s[0], &w = s[1], &gamma = s[2], &y = s[3], &out = s[4];
    const torch::Tensor g_out = grads[0].contiguous();
    const int rows = int(y.size(0)), C = int(y.size(1));
    torch::Tensor g_y = torch::empty_like(y), g_gamma = torch::empty({C}), g_beta = torch::empty({C});
    bn_relu_backward(y.data_ptr<float>(), out.data_ptr<float>(), g_out.data_ptr<float>(), rows, C,
                     gamma.data_ptr<float>(), s[5].data_ptr<float>(), s[6].data_ptr<float>(), g_y.data_ptr<float>(),
                     g_gamma.data_ptr<float>(), g_beta.data_ptr<float>());
    const auto* map = reinterpret_cast<const KernelMap*>(ctx->saved_data["map"].toInt());
    const tensor_list g = conv_backward(x, w, g_y, *map, ctx->saved_data["transposed"].toBool());
    return {g[0], g[1], g_gamma, g_beta, torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor(),
            torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

torch::Tensor sparse_conv(const torch::Tensor& x, const torch::Tensor& w, const KernelMap& map, bool transposed) {
  TORCH_CHECK(x.dim() == 2 && w.dim() == 3 && x.size(1) == w.size(1) && w.size(0) == map.K, "sparse_conv: bad shapes");
  TORCH_CHECK(x.size(0) == (transposed ? map.n_out : map.n_in), "sparse_conv: rows do not match the map");
  TORCH_CHECK(x.scalar_type() == torch::kFloat32, "sparse_conv: float32 only");
  TORCH_CHECK(!(transposed && map.symmetric), "sparse_conv: a symmetric map is not transposed");
  return SparseConvFn::apply(x, w, &map, transposed);
}

ConvBlockImpl::ConvBlockImpl(int cin, int cout, int K) {
  // Kaiming-uniform-like init over the fan-in K * cin.
  const double bound = std::sqrt(6.0 / double(K * cin));
  weight = register_parameter("weight", torch::empty({K, cin, cout}).uniform_(-bound, bound));
  bn = register_module("bn", torch::nn::BatchNorm1d(torch::nn::BatchNormOptions(cout).momentum(0.02)));
}

torch::Tensor ConvBlockImpl::forward(const torch::Tensor& x, const KernelMap& map, bool transposed) {
  const int rows = transposed ? map.n_in : map.n_out;
  if (is_training() && fused && rows > 1) {
    TORCH_CHECK(x.scalar_type() == torch::kFloat32 && x.size(0) == (transposed ? map.n_out : map.n_in),
                "conv block: rows do not match the map");
    auto& o = bn->options;
    return ConvBnReluFn::apply(x, weight, bn->weight, bn->bias, &map, transposed, bn->running_mean, bn->running_var,
                               o.momentum().value(), o.eps());
  }
  torch::Tensor y = sparse_conv(x, weight, map, transposed);
  if (y.size(0) > 1 || !is_training()) y = bn->forward(y);
  return torch::relu(y);
}

}  // namespace sylva::learning
