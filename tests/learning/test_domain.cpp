// Issue 20: the network's input does not depend on how the sensor is mounted (base frame, height
// above the scan's ground estimate), the sensor-domain augmentation keeps labels with their points,
// and the fused training block (conv + batch norm + ReLU in one autograd node) equals torch's ops.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "augment.hpp"
#include "classifier_impl.hpp"
#include "ground.hpp"
#include "kernel_map.hpp"
#include "sparse_conv.hpp"
#include "voxelize.hpp"

using namespace sylva::learning;
using sylva::SE3;
using sylva::SO3;

namespace {

// A base-frame scene: ground sloping 10 % in x, trunks (vertical lines) and a bush.
std::vector<Eigen::Vector3f> scene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-20.f, 20.f), h(0.f, 1.f);
  std::vector<Eigen::Vector3f> p;
  const auto ground = [](float x) { return 0.1f * x; };
  for (int i = 0; i < 20000; ++i) {
    const float x = u(rng), y = u(rng);
    p.emplace_back(x, y, ground(x));
  }
  for (int t = 0; t < 12; ++t) {
    const float x = u(rng), y = u(rng);
    for (int k = 0; k < 200; ++k) p.emplace_back(x + 0.1f * h(rng), y + 0.1f * h(rng), ground(x) + 8.f * h(rng));
  }
  return p;
}

// The same base-frame points as a sensor at T_base_lidar would report them.
sylva::PointCloud as_seen_from(const std::vector<Eigen::Vector3f>& base, const SE3& T_base_lidar) {
  sylva::PointCloud c;
  const SE3 T = T_base_lidar.inverse();
  for (const auto& p : base) c.xyz.push_back(T * p.cast<double>());
  return c;
}

}  // namespace

TEST(GroundInput, FeaturesDoNotDependOnMountingHeightOrTilt) {
  const std::vector<Eigen::Vector3f> base = scene(1);
  NetConfig cfg;
  std::vector<std::vector<float>> per_point;  // each point's voxel features
  for (const SE3& T : {SE3(SO3(), Eigen::Vector3d(0.2, 0, 0.5)), SE3(SO3(), Eigen::Vector3d(0.2, 0, 2.0)),
                       SE3(SO3::from_rpy(0.1, -0.15, 0.0), Eigen::Vector3d(0.2, 0, 1.0))}) {
    const VoxelScan v = voxelize(net_points(as_seen_from(base, T), T, cfg), nullptr, cfg);
    std::vector<float> f;
    for (std::size_t i = 0; i < base.size(); ++i)
      for (int k = 0; k < kInFeatures; ++k)
        f.push_back(v.point_voxel[i] < 0 ? -9.f : v.feats[std::size_t(v.point_voxel[i]) * kInFeatures + k]);
    per_point.push_back(f);
  }
  // Float rounding of the transforms moves a point across a voxel border now and then; nothing else differs.
  for (std::size_t k = 1; k < per_point.size(); ++k) {
    std::size_t differ = 0;
    for (std::size_t i = 0; i < per_point[0].size(); ++i) differ += std::abs(per_point[k][i] - per_point[0][i]) > 1e-3f;
    EXPECT_LT(differ, per_point[0].size() / 500) << "mounting " << k;
  }
}

TEST(GroundInput, HeightAboveGroundOnASlopeWithTrunks) {
  const std::vector<Eigen::Vector3f> base = scene(2);
  GroundEstimate g;
  g.build(base, std::vector<std::uint8_t>(base.size(), 1), Eigen::Vector3f::Zero());
  double worst = 0;
  for (float x = -15; x <= 15; x += 1.3f)
    for (float y = -15; y <= 15; y += 1.7f) worst = std::max(worst, double(std::abs(g.at(x, y) - 0.1f * x)));
  EXPECT_LT(worst, 0.12);  // 1 m cells on a 10 % slope: the second-lowest return of a cell
}

TEST(SensorAugment, LabelsStayWithTheirPoints) {
  TrainScan s;
  std::mt19937 rng(3);
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 512; ++c) {
      const double az = 2 * M_PI * c / 512, el = (-16.6 + 0.52 * r) * M_PI / 180, d = 5 + r;
      s.points.emplace_back(float(d * std::cos(el) * std::cos(az)), float(d * std::cos(el) * std::sin(az)), float(d * std::sin(el)));
      s.labels.push_back(std::uint16_t(r));  // label = ring, so alignment is checkable
      s.rings.push_back(std::uint16_t(r));
    }
  SensorAugment all;
  all.ring_thinning = all.beam_dropout = all.range_noise = all.far_dropout = all.sector_dropout = all.density = 1.0;
  for (int k = 0; k < 5; ++k) {
    TrainScan t = s;
    sensor_augment(t, all, rng);
    ASSERT_EQ(t.points.size(), t.labels.size());
    ASSERT_EQ(t.points.size(), t.rings.size());
    EXPECT_LT(t.points.size(), s.points.size());
    EXPECT_GT(t.points.size(), 0u);
    for (std::size_t i = 0; i < t.points.size(); ++i) ASSERT_EQ(t.labels[i], t.rings[i]);
  }
}

TEST(FusedTraining, ConvBatchNormReluEqualsTorchOps) {
  torch::manual_seed(7);
  std::vector<int> coords;
  std::mt19937 rng(7);
  std::bernoulli_distribution keep(0.4);
  for (int x = 0; x < 10; ++x)
    for (int y = 0; y < 10; ++y)
      for (int z = 0; z < 6; ++z)
        if (keep(rng)) coords.insert(coords.end(), {x, y, z});
  const Pyramid p = build_pyramid(coords, 2);
  for (const bool transposed : {false, true}) {
    const KernelMap& map = transposed ? p.down[0] : p.sub[0];
    const int cin = 8, cout = 16, K = map.K;
    const int n_in = transposed ? map.n_out : map.n_in;
    ConvBlock a(cin, cout, K), b(cin, cout, K);
    b->fused = false;
    {
      torch::NoGradGuard g;
      b->weight.copy_(a->weight);
      a->bn->weight.uniform_(0.5, 1.5), a->bn->bias.uniform_(-0.5, 0.5);
      b->bn->weight.copy_(a->bn->weight), b->bn->bias.copy_(a->bn->bias);
    }
    const torch::Tensor x0 = torch::randn({n_in, cin});
    torch::Tensor xa = x0.clone().requires_grad_(true), xb = x0.clone().requires_grad_(true);
    const torch::Tensor ya = a->forward(xa, map, transposed), yb = b->forward(xb, map, transposed);
    const torch::Tensor g = torch::randn_like(yb);
    (ya * g).sum().backward();
    (yb * g).sum().backward();
    const auto close = [](const torch::Tensor& u, const torch::Tensor& v) {
      return (u - v).abs().max().item<double>() <= 1e-4 * std::max(1.0, v.abs().max().item<double>());
    };
    EXPECT_TRUE(close(ya, yb)) << "forward, transposed " << transposed;
    EXPECT_TRUE(close(xa.grad(), xb.grad())) << "input gradient";
    EXPECT_TRUE(close(a->weight.grad(), b->weight.grad())) << "weight gradient";
    EXPECT_TRUE(close(a->bn->weight.grad(), b->bn->weight.grad())) << "gamma gradient";
    EXPECT_TRUE(close(a->bn->bias.grad(), b->bn->bias.grad())) << "beta gradient";
    EXPECT_TRUE(close(a->bn->running_mean, b->bn->running_mean)) << "running mean";
    EXPECT_TRUE(close(a->bn->running_var, b->bn->running_var)) << "running variance";
  }
}
