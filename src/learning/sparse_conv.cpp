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

struct SparseConvFn : torch::autograd::Function<SparseConvFn> {
  static torch::Tensor forward(AutogradContext* ctx, torch::Tensor x, torch::Tensor w, const KernelMap* map,
                               bool transposed) {
    x = x.contiguous();
    w = w.contiguous();
    ctx->save_for_backward({x, w});
    ctx->saved_data["map"] = reinterpret_cast<std::int64_t>(map);
    ctx->saved_data["transposed"] = transposed;
    const int rows = fwd_rows(*map, transposed), K = map->K;
    const int cin = int(w.size(1)), cout = int(w.size(2));
    torch::Tensor out = torch::empty({rows, cout}, x.options());
    if (rows > 0) gather_gemm(x.data_ptr<float>(), cin, w.data_ptr<float>(), cout, fwd_table(*map, transposed), rows, K,
                              out.data_ptr<float>());
    return out;
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor& x = saved[0];
    const torch::Tensor& w = saved[1];
    const auto* map = reinterpret_cast<const KernelMap*>(ctx->saved_data["map"].toInt());
    const bool transposed = ctx->saved_data["transposed"].toBool();
    const torch::Tensor g = grads[0].contiguous();
    const int K = map->K, cin = int(w.size(1)), cout = int(w.size(2));
    torch::Tensor gx, gw;
    if (x.requires_grad()) {
      // d x[i] = sum_k g[out(i, k)] @ w[k]^T: the same fused kernel over the transposed table; a
      // symmetric map is its own transpose with the offsets reversed (out(i, k) = nbr[i][K-1-k]).
      const torch::Tensor wt = (map->symmetric ? w.flip(0) : w).transpose(1, 2).contiguous();
      gx = torch::empty_like(x);
      if (x.size(0) > 0) gather_gemm(g.data_ptr<float>(), cout, wt.data_ptr<float>(), cin, bwd_table(*map, transposed),
                                     bwd_rows(*map, transposed), K, gx.data_ptr<float>());
    }
    gw = torch::empty_like(w);
    weight_grad(x.data_ptr<float>(), cin, g.data_ptr<float>(), cout, fwd_table(*map, transposed),
                fwd_rows(*map, transposed), K, gw.data_ptr<float>());
    return {gx, gw, torch::Tensor(), torch::Tensor()};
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
  torch::Tensor y = sparse_conv(x, weight, map, transposed);
  if (y.size(0) > 1 || !is_training()) y = bn->forward(y);
  return torch::relu(y);
}

}  // namespace sylva::learning
