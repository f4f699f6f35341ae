// Grid metrics (ON §VI-B): footprint raster and the obstacle / steep-cell counts.
#include <cmath>

#include <gtest/gtest.h>

#include "sylva/eval/grid_metrics.hpp"

using namespace sylva::eval;

TEST(GridEvaluation, FootprintRectangleFollowsTheHeading) {
  const Raster r{-5, -5, 0.1, 100, 100};
  // 1.0 m long, 0.4 m wide, heading along +y: 4 cells across x, 10 along y.
  const auto m = footprint_mask(r, {Eigen::Vector3d(0.0, 0.0, M_PI / 2)}, 1.0, 0.4);
  std::size_t n = 0;
  for (auto v : m) n += v;
  EXPECT_EQ(n, 40u);
  EXPECT_EQ(m[std::size_t(r.index(0.15, 0.45))], 1);
  EXPECT_EQ(m[std::size_t(r.index(0.45, 0.15))], 0);
}

TEST(GridEvaluation, CountsOnlyObservedCells) {
  const Raster r{0, 0, 0.5, 1, 4};  // 0.25 m^2 cells
  const std::vector<std::uint8_t> observed = {1, 1, 1, 0}, traversed = {1, 1, 0, 1}, rigid = {0, 0, 1, 1};
  const std::vector<float> obstacle = {1, 0, 1, 1};
  const float steep = float(50 * M_PI / 180), flat = 0.1f;
  const std::vector<float> s_std = {steep, steep, steep, steep}, s_merged = {flat, steep, flat, NAN};
  const GridMetrics g = evaluate_grid(r, observed, obstacle, s_std, s_merged, traversed, rigid, 45.0);
  EXPECT_DOUBLE_EQ(g.detected_obstacle_m2, 0.5);       // cells 0 and 2 (3 is unobserved)
  EXPECT_DOUBLE_EQ(g.intersecting_obstacle_m2, 0.25);  // cell 0
  EXPECT_DOUBLE_EQ(g.false_obstacle_percent, 50.0);
  EXPECT_EQ(g.true_obstacle_cells, 1u);
  EXPECT_DOUBLE_EQ(g.obstacle_recall, 1.0);
  EXPECT_EQ(g.steep_cells_standard, 2u);
  EXPECT_EQ(g.steep_cells_merged, 1u);
}
