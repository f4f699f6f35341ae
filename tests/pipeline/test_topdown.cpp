// traversability.png of `sylva run`: viridis ends (dark blue / yellow); per column the least
// traversable scored voxel within robot height above the ground.
#include <gtest/gtest.h>

#include "sylva/pipeline/topdown.hpp"

using namespace sylva;

TEST(Topdown, ViridisEnds) {
  const auto lo = pipeline::viridis(0.0), hi = pipeline::viridis(1.0);
  EXPECT_LT(lo[2] - 0, 90);
  EXPECT_GT(lo[2], lo[1]);  // dark blue-purple
  EXPECT_GT(hi[0], 200);
  EXPECT_GT(hi[1], 200);
  EXPECT_LT(hi[2], 60);  // yellow
}

TEST(Topdown, LowestScoredVoxelPerColumn) {
  std::vector<map::OccupiedVoxel> v(4);
  v[0].key = {0, 0, 0}, v[0].p_traversability = 0.9f, v[0].scored = true;   // ground, traversable
  v[1].key = {0, 0, 5}, v[1].p_traversability = 0.1f, v[1].scored = true;   // canopy above it
  v[2].key = {2, 1, 3}, v[2].p_traversability = 0.05f, v[2].scored = true;  // a stem
  v[3].key = {1, 0, 0}, v[3].p_traversability = 0.5f;                       // no score fused
  const io::Image8 im = pipeline::traversability_image(v);
  ASSERT_EQ(im.width, 3);
  ASSERT_EQ(im.height, 2);
  auto px = [&](int x, int y) { return &im.data[(std::size_t(im.height - 1 - y) * im.width + x) * 3]; };
  EXPECT_GT(px(0, 0)[1], 150);  // yellow-green, not the canopy's blue
  EXPECT_LT(px(2, 1)[1], 100);
  EXPECT_EQ(px(1, 0)[0] + px(1, 0)[1] + px(1, 0)[2], 0);  // unknown: black
  const io::Image8 empty = pipeline::traversability_image({});
  EXPECT_EQ(empty.width, 1);
}

TEST(Topdown, TrunkOnTraversableGroundStandsOut) {
  // 0.1 m voxels, a 1.1 m robot: a trunk 0.6 m above the ground darkens its column; a crown 3 m up
  // over the next column does not.
  std::vector<map::OccupiedVoxel> v(4);
  v[0].key = {0, 0, 0}, v[0].p_traversability = 0.95f, v[0].scored = true;  // ground
  v[1].key = {0, 0, 6}, v[1].p_traversability = 0.05f, v[1].scored = true;  // trunk
  v[2].key = {1, 0, 0}, v[2].p_traversability = 0.95f, v[2].scored = true;  // ground
  v[3].key = {1, 0, 30}, v[3].p_traversability = 0.05f, v[3].scored = true;  // crown overhead
  const io::Image8 im = pipeline::traversability_image(v, 0.1, 1.1);
  ASSERT_EQ(im.width, 2);
  const auto trunk = pipeline::viridis(0.05), ground = pipeline::viridis(0.95);
  EXPECT_TRUE(std::equal(trunk.begin(), trunk.end(), &im.data[0]));
  EXPECT_TRUE(std::equal(ground.begin(), ground.end(), &im.data[3]));
}
