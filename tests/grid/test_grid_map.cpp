// The rolling grid (ON §V-B, grid_map): moving the window copies no data.
#include <cmath>

#include <gtest/gtest.h>

#include "sylva/core/error.hpp"
#include "sylva/grid/grid_map.hpp"

using sylva::grid::GridMap;

TEST(GridMap, MoveKeepsStorageAndClearsEnteringCells) {
  GridMap map(0.1, 100);
  const int a = map.add_layer("a", NAN), b = map.add_layer("b", 0.f);
  // A value at a world point, and its storage slot.
  const Eigen::Vector2d p(1.23, -2.34);
  const Eigen::Vector2i g = map.lattice(p);
  ASSERT_TRUE(map.contains(g));
  const std::size_t s = map.slot(g);
  map.data(a)[s] = 7.f;
  map.data(b)[s] = 3.f;
  const float* storage_a = map.data(a).data();
  const float* storage_b = map.data(b).data();
  // Fill a whole row of cells that will leave the window on the move.
  for (int i = 0; i < 100; ++i) map.data(a)[map.slot(i, 0)] = 1.f;

  map.move_to(Eigen::Vector2d(2.0, 1.0));  // 20 x 10 cells
  EXPECT_EQ(map.data(a).data(), storage_a);  // same buffers: nothing reallocated or copied
  EXPECT_EQ(map.data(b).data(), storage_b);
  EXPECT_EQ(map.origin(), Eigen::Vector2i(20 - 50, 10 - 50));
  ASSERT_TRUE(map.contains(g));
  EXPECT_EQ(map.slot(g), s);  // the cell kept its slot
  EXPECT_EQ(map.data(a)[s], 7.f);
  EXPECT_EQ(map.data(b)[s], 3.f);
  // Cells that entered the window hold the empty values, whichever slots they reuse.
  for (int i = 0; i < 100; ++i) {
    EXPECT_TRUE(std::isnan(map.data(a)[map.slot(i, 99)])) << i;  // new top rows
    EXPECT_TRUE(std::isnan(map.data(a)[map.slot(99, i)])) << i;  // new right columns
    EXPECT_EQ(map.data(b)[map.slot(99, i)], 0.f);
  }
  // Back again: the cell is still there, the entering ones are cleared.
  map.move_to(Eigen::Vector2d(0.0, 0.0));
  EXPECT_EQ(map.data(a)[map.slot(g)], 7.f);
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(std::isnan(map.data(a)[map.slot(i, 0)])) << i;
  // A jump larger than the window clears everything.
  map.move_to(Eigen::Vector2d(100.0, 0.0));
  EXPECT_FALSE(map.contains(g));
  for (float v : map.data(a)) ASSERT_TRUE(std::isnan(v));
  EXPECT_EQ(map.data(a).data(), storage_a);
}

TEST(GridMap, UnwrappedIsWindowOrderAndLayersAreNamed) {
  GridMap map(0.5, 4);
  const int a = map.add_layer("a", 0.f);
  EXPECT_EQ(map.layer("a"), a);
  EXPECT_THROW(map.layer("b"), sylva::Error);
  EXPECT_THROW(map.add_layer("a", 0.f), sylva::Error);
  map.move_to(Eigen::Vector2d(3.3, -1.2));  // wraps storage
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) map.data(a)[map.slot(i, j)] = float(10 * j + i);
  const auto u = map.unwrapped(a);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) EXPECT_EQ(u[std::size_t(j * 4 + i)], float(10 * j + i));
}
