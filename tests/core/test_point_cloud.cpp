#include <cmath>

#include <gtest/gtest.h>

#include "sylva/core/error.hpp"
#include "sylva/core/point_cloud.hpp"

using namespace sylva;

namespace {
PointCloud make_cloud(std::size_t n) {
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.xyz.emplace_back(double(i), 2.0 * i, -1.0 * i);
    c.intensity.push_back(float(i) * 10.0f);
    c.time.push_back(float(i) * 0.01f);
    c.ring.push_back(static_cast<std::uint16_t>(i % 4));
  }
  c.add_extra("range").values.assign(n, 5.0);
  c.stamp = 12.5;
  return c;
}
}  // namespace

TEST(PointCloud, SelectKeepsEveryFieldAligned) {
  const PointCloud c = make_cloud(10);
  const PointCloud s = select(c, std::vector<std::size_t>{7, 2, 2});
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.xyz[0], Eigen::Vector3d(7, 14, -7));
  EXPECT_FLOAT_EQ(s.intensity[1], 20.0f);
  EXPECT_FLOAT_EQ(s.time[0], 0.07f);
  EXPECT_EQ(s.ring[0], 3);
  EXPECT_FALSE(s.has_label());
  ASSERT_NE(s.extra("range"), nullptr);
  EXPECT_EQ(s.extra("range")->values.size(), 3u);
  EXPECT_DOUBLE_EQ(s.stamp, 12.5);
  EXPECT_THROW(select(c, std::vector<std::size_t>{10}), Error);
}

TEST(PointCloud, RemoveNonFinite) {
  PointCloud c = make_cloud(5);
  c.xyz[1].x() = NAN;
  c.xyz[3].z() = INFINITY;
  EXPECT_EQ(remove_non_finite(c), 2u);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.intensity.size(), 3u);
  EXPECT_FLOAT_EQ(c.intensity[1], 20.0f);
  c.check_consistent();
}

TEST(PointCloud, TransformMatchesMatrix) {
  const PointCloud c = make_cloud(4);
  const SE3 T(SO3::exp(Eigen::Vector3d(0.1, -0.4, 1.3)), Eigen::Vector3d(3, 4, 5));
  const PointCloud t = transformed(c, T);
  for (std::size_t i = 0; i < c.size(); ++i)
    EXPECT_LT((t.xyz[i] - (T.matrix() * c.xyz[i].homogeneous()).head<3>()).norm(), 1e-12);
}

TEST(PointCloud, ConsistencyAndFieldNames) {
  PointCloud c = make_cloud(3);
  EXPECT_EQ(c.field_names(), (std::vector<std::string>{"x", "y", "z", "intensity", "time", "ring", "range"}));
  c.ring.pop_back();
  EXPECT_THROW(c.check_consistent("f.ply"), Error);
  try {
    c.check_consistent("f.ply");
  } catch (const Error& e) {
    EXPECT_EQ(e.message(), "field 'ring' has 2 values for 3 points (f.ply)");
  }
}

TEST(PointCloud, BoundsIgnoreNonFiniteAndEmpty) {
  PointCloud c;
  EXPECT_FALSE(bounds(c).has_value());
  c.xyz = {{1, 2, 3}, {NAN, 0, 0}, {-1, 5, 0}};
  const auto b = bounds(c);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->min, Eigen::Vector3d(-1, 2, 0));
  EXPECT_EQ(b->max, Eigen::Vector3d(1, 5, 3));
}
