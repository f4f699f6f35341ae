// The inference path without libtorch ops (issue 5 speed): the fused conv kernel against a dense
// torch::conv3d reference, and the folded network against MinkUNetImpl::forward in eval mode.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "classifier_impl.hpp"
#include "conv_kernels.hpp"
#include "inference.hpp"
#include "kernel_map.hpp"

using namespace sylva::learning;

namespace {

constexpr int D = 8;

// Random distinct voxels of a D^3 grid, occupancy `fill`.
std::vector<int> random_coords(double fill, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution keep(fill);
  std::vector<int> c;
  for (int x = 0; x < D; ++x)
    for (int y = 0; y < D; ++y)
      for (int z = 0; z < D; ++z)
        if (keep(rng)) c.insert(c.end(), {x, y, z});
  return c;
}

// rows at `coords` -> 1 x C x D x D x D with zeros elsewhere, and back.
torch::Tensor index_of(const std::vector<int>& c) {
  std::vector<long> idx;
  for (std::size_t i = 0; i < c.size(); i += 3) idx.push_back((c[i] * D + c[i + 1]) * D + c[i + 2]);
  return torch::tensor(idx);
}
torch::Tensor to_dense(const torch::Tensor& rows, const torch::Tensor& idx) {
  return torch::zeros({D * D * D, rows.size(1)}).index_copy(0, idx, rows).t().reshape({1, rows.size(1), D, D, D});
}
torch::Tensor from_dense(const torch::Tensor& t, const torch::Tensor& idx) {
  return t.reshape({t.size(1), -1}).t().index_select(0, idx);
}

double rel_diff(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>() / std::max(1.0, b.abs().max().item<double>());
}

}  // namespace

TEST(FusedConv, TwoSourcesBiasReluEqualDenseConv3d) {
  torch::manual_seed(3);
  const std::vector<int> coords = random_coords(0.3, 1);
  const Level level = make_level(coords, nullptr);
  const KernelMap map = submanifold_map(level);
  const torch::Tensor idx = index_of(level.coords);
  for (const int cout : {16, 24, 48, 5}) {  // fixed-width paths and the generic one
    const int ca = 7, cb = 9;
    const torch::Tensor xa = torch::randn({level.size(), ca}), xb = torch::randn({level.size(), cb});
    const torch::Tensor w = torch::randn({27, ca + cb, cout}), b = torch::randn({cout});
    torch::Tensor out = torch::empty({level.size(), cout});
    FusedConv c;
    c.xa = xa.data_ptr<float>(), c.ca = ca, c.xb = xb.data_ptr<float>(), c.cb = cb;
    c.w = w.data_ptr<float>(), c.bias = b.data_ptr<float>(), c.cout = cout, c.relu = true;
    c.table = map.nbr.data(), c.rows = map.n_out, c.K = 27, c.out = out.data_ptr<float>();
    fused_conv(c);
    const torch::Tensor wd = w.permute({2, 1, 0}).reshape({cout, ca + cb, 3, 3, 3});
    const torch::Tensor ref = torch::relu(
        from_dense(torch::conv3d(to_dense(torch::cat({xa, xb}, 1), idx), wd, b, 1, 1), idx));
    EXPECT_LT(rel_diff(out, ref), 1e-5) << "cout " << cout;
    EXPECT_GT((out == 0).sum().item<long>(), 0) << "ReLU clipped nothing: the test would not see it";
  }
}

TEST(FoldedNet, EqualsTorchForwardInEval) {
  torch::manual_seed(4);
  MinkUNet net{NetConfig{}};
  {  // batch-norm statistics away from 0 / 1, so that folding them matters
    torch::NoGradGuard g;
    for (auto& m : net->modules(false))
      if (auto* bn = m->as<torch::nn::BatchNorm1dImpl>()) {
        bn->running_mean.uniform_(-0.5, 0.5);
        bn->running_var.uniform_(0.5, 2.0);
        bn->weight.uniform_(0.5, 1.5);
        bn->bias.uniform_(-0.3, 0.3);
      }
  }
  net->eval();
  const Pyramid p = build_pyramid(random_coords(0.25, 2), net->levels());
  const torch::Tensor feats = torch::rand({p.levels[0].size(), kInFeatures});
  torch::Tensor ref;
  {
    torch::NoGradGuard g;
    ref = net->forward(feats, p);
  }
  const FoldedNet folded = fold(*net);
  InferenceBuffers buf;
  std::vector<float> out;
  for (int pass = 0; pass < 2; ++pass) {  // the second pass reuses the buffers
    infer(folded, feats.data_ptr<float>(), p, buf, out);
    const int stride = folded.head1.cout;
    ASSERT_EQ(out.size(), std::size_t(p.levels[0].size()) * stride);
    const torch::Tensor got = torch::from_blob(out.data(), {p.levels[0].size(), stride}).slice(1, 0, 1 + kNumLabels);
    EXPECT_LT(rel_diff(got, ref), 1e-4) << "pass " << pass;
  }
}

TEST(Classifier, BufferReuseDoesNotLeakBetweenScans) {
  const Classifier clf;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-8, 8);
  const auto scan = [&](int n) {
    sylva::PointCloud c;
    for (int i = 0; i < n; ++i) c.xyz.emplace_back(u(rng), u(rng), 0.1 * u(rng));
    return c;
  };
  const sylva::PointCloud a = scan(3000), b = scan(5000);
  const Classification first = clf.classify(a);
  clf.classify(b);
  const Classification again = clf.classify(a);
  EXPECT_GT(first.voxels, 1000);
  EXPECT_EQ(first.voxels, again.voxels);
  EXPECT_EQ(first.label, again.label);
  const auto finite = [](std::vector<float> s) {  // NaN (outside the range gate) compares unequal
    for (float& v : s) v = std::isnan(v) ? -1.f : v;
    return s;
  };
  EXPECT_EQ(finite(first.score), finite(again.score));
}
