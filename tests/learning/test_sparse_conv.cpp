// Sparse convolution vs torch dense ops on a fully occupied grid (issue 5, D4.4 §3).
#include <gtest/gtest.h>

#include "kernel_map.hpp"
#include "sparse_conv.hpp"

using namespace sylva::learning;

namespace {

constexpr int D = 6;  // grid side (even: stride 2 covers it)

std::vector<int> dense_coords() {
  std::vector<int> c;
  for (int x = 0; x < D; ++x)
    for (int y = 0; y < D; ++y)
      for (int z = 0; z < D; ++z) c.insert(c.end(), {x, y, z});
  return c;
}

// rows (x-major like dense_coords) x C <-> 1 x C x D x D x D
torch::Tensor to_dense(const torch::Tensor& rows, int d) { return rows.t().reshape({1, rows.size(1), d, d, d}); }
torch::Tensor from_dense(const torch::Tensor& t) { return t.reshape({t.size(1), -1}).t(); }

double max_diff(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

}  // namespace

TEST(SparseConv, SubmanifoldEqualsConv3dForwardAndGradients) {
  torch::manual_seed(0);
  const Level level = make_level(dense_coords(), nullptr);
  const KernelMap map = submanifold_map(level);
  const int cin = 5, cout = 16;
  torch::Tensor x = torch::randn({level.size(), cin}, torch::requires_grad());
  torch::Tensor w = torch::randn({27, cin, cout}, torch::requires_grad());
  const torch::Tensor g = torch::randn({level.size(), cout});
  torch::Tensor y = sparse_conv(x, w, map, false);
  (y * g).sum().backward();

  torch::Tensor xd = x.detach().clone().requires_grad_(true);
  // torch weight [cout, cin, 3, 3, 3] with offset k = kd * 9 + kh * 3 + kw.
  torch::Tensor wd = w.detach().permute({2, 1, 0}).reshape({cout, cin, 3, 3, 3}).clone().requires_grad_(true);
  torch::Tensor yd = from_dense(torch::conv3d(to_dense(xd, D), wd, torch::Tensor(), 1, 1));
  (yd * g).sum().backward();
  EXPECT_LT(max_diff(y, yd), 1e-5 * std::max(1.0, yd.abs().max().item<double>()));
  EXPECT_LT(max_diff(x.grad(), xd.grad()), 1e-5 * std::max(1.0, xd.grad().abs().max().item<double>()));
  const torch::Tensor gw = wd.grad().reshape({cout, cin, 27}).permute({2, 1, 0});
  EXPECT_LT(max_diff(w.grad(), gw), 1e-5 * std::max(1.0, gw.abs().max().item<double>()));
}

TEST(SparseConv, StrideTwoAndTransposedEqualConv3d) {
  torch::manual_seed(1);
  const Level fine = make_level(dense_coords(), nullptr);
  Level coarse;
  const KernelMap map = downsample_map(fine, &coarse);
  ASSERT_EQ(coarse.size(), (D / 2) * (D / 2) * (D / 2));
  // Coarse rows follow first-seen order: reorder to x-major to compare with dense layouts.
  std::vector<long> order(coarse.size());
  for (int r = 0; r < coarse.size(); ++r) {
    const int* c = &coarse.coords[3 * r];
    order[(c[0] * (D / 2) + c[1]) * (D / 2) + c[2]] = r;
  }
  const torch::Tensor perm = torch::tensor(order);
  const int cin = 16, cout = 8;
  torch::Tensor x = torch::randn({fine.size(), cin}, torch::requires_grad());
  torch::Tensor w = torch::randn({8, cin, cout}, torch::requires_grad());
  const torch::Tensor g = torch::randn({coarse.size(), cout});
  torch::Tensor y = sparse_conv(x, w, map, false).index_select(0, perm);
  (y * g).sum().backward();
  torch::Tensor xd = x.detach().clone().requires_grad_(true);
  torch::Tensor wd = w.detach().permute({2, 1, 0}).reshape({cout, cin, 2, 2, 2}).clone().requires_grad_(true);
  torch::Tensor yd = from_dense(torch::conv3d(to_dense(xd, D), wd, torch::Tensor(), {2, 2, 2}, {0, 0, 0}));
  (yd * g).sum().backward();
  EXPECT_LT(max_diff(y, yd), 1e-5 * std::max(1.0, yd.abs().max().item<double>()));
  EXPECT_LT(max_diff(x.grad(), xd.grad()), 1e-5 * std::max(1.0, xd.grad().abs().max().item<double>()));
  EXPECT_LT(max_diff(w.grad(), wd.grad().reshape({cout, cin, 8}).permute({2, 1, 0})), 1e-4);

  // Transposed: coarse (x-major) -> fine, against conv_transpose3d (weight [cin, cout, 2, 2, 2]).
  torch::Tensor xc = torch::randn({coarse.size(), cout});
  torch::Tensor xs = torch::zeros_like(xc).index_copy(0, perm, xc).requires_grad_(true);  // to row order
  torch::Tensor wt = torch::randn({8, cout, cin}, torch::requires_grad());
  const torch::Tensor gf = torch::randn({fine.size(), cin});
  torch::Tensor yt = sparse_conv(xs, wt, map, true);
  (yt * gf).sum().backward();
  torch::Tensor xcd = xc.clone().requires_grad_(true);
  torch::Tensor wtd = wt.detach().permute({1, 2, 0}).reshape({cout, cin, 2, 2, 2}).clone().requires_grad_(true);
  torch::Tensor ytd = from_dense(torch::conv_transpose3d(to_dense(xcd, D / 2), wtd, torch::Tensor(), {2, 2, 2}, {0, 0, 0}));
  (ytd * gf).sum().backward();
  EXPECT_LT(max_diff(yt, ytd), 1e-5 * std::max(1.0, ytd.abs().max().item<double>()));
  EXPECT_LT(max_diff(xs.grad().index_select(0, perm), xcd.grad()), 1e-5 * std::max(1.0, xcd.grad().abs().max().item<double>()));
  EXPECT_LT(max_diff(wt.grad(), wtd.grad().reshape({cout, cin, 8}).permute({2, 0, 1})), 1e-4);
}

TEST(SparseConv, StrideTwoCoordinates) {
  const Level fine = make_level({-3, -1, 0, -4, -2, 1, 5, 2, -7, 4, 3, -8}, nullptr);
  Level coarse;
  const KernelMap map = downsample_map(fine, &coarse);
  // floor(c / 2): (-3,-1,0),(-4,-2,1) -> (-2,-1,0); (5,2,-7),(4,3,-8) -> (2,1,-4)
  ASSERT_EQ(coarse.size(), 2);
  EXPECT_EQ(coarse.coords, (std::vector<int>{-2, -1, 0, 2, 1, -4}));
  EXPECT_EQ(map.nbr[0 * 8 + 6], 0);  // (-3,-1,0): odd x, odd y, even z -> k = 4 + 2
  EXPECT_EQ(map.nbr[0 * 8 + 1], 1);  // (-4,-2,1): k = 1
  EXPECT_EQ(map.nbr_t[2 * 8 + 5], 1);  // (5,2,-7): k = 4 + 1
  EXPECT_EQ(map.nbr_t[3 * 8 + 2], 1);
}

TEST(SparseConv, EmptyInput) {
  const Pyramid p = build_pyramid({}, 4);
  ASSERT_EQ(p.levels.size(), 4u);
  torch::Tensor x = torch::zeros({0, 3}, torch::requires_grad());
  torch::Tensor w = torch::randn({27, 3, 16}, torch::requires_grad());
  torch::Tensor y = sparse_conv(x, w, p.sub[0], false);
  EXPECT_EQ(y.size(0), 0);
  y.sum().backward();
  EXPECT_EQ(w.grad().abs().sum().item<double>(), 0.0);
  torch::Tensor yd = sparse_conv(y, torch::randn({8, 16, 16}), p.down[0], false);
  EXPECT_EQ(yd.size(0), 0);
}
