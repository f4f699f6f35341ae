// The local planner on hand-made grids (issue 23): around a trunk, through grass when the grid says
// it is traversable, stopping before a wall; and the closed loop of planner, follower and platform.
#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>

#include "sylva/grid/grid_map.hpp"
#include "sylva/grid/semantic_grid.hpp"
#include "sylva/navigation/cost_grid.hpp"
#include "sylva/navigation/planner.hpp"

using namespace sylva;
using namespace sylva::navigation;

namespace {

// A 20 m window of 0.1 m cells around the origin with the layers the planner reads: flat ground,
// every cell known, no obstacle.
grid::GridMap flat_grid() {
  grid::GridMap m(0.1, 200);
  m.move_to(Eigen::Vector2d::Zero());
  for (const char* name : {grid::layer::kMerged, grid::layer::kElevation, grid::layer::kSlopeMerged,
                           grid::layer::kSlopeElevation, grid::layer::kObstacle})
    m.add_layer(name, 0.f);
  return m;
}

void set_disc(grid::GridMap& m, const char* layer, const Eigen::Vector2d& c, double r, float v) {
  std::vector<float>& d = m.data(m.layer(layer));
  for (int j = 0; j < m.size(); ++j)
    for (int i = 0; i < m.size(); ++i) {
      const Eigen::Vector2i g = m.origin() + Eigen::Vector2i(i, j);
      if ((m.center(g) - c).norm() <= r) d[m.slot(g)] = v;
    }
}

void set_band(grid::GridMap& m, const char* layer, double x0, double x1, double y0, double y1, float v) {
  std::vector<float>& d = m.data(m.layer(layer));
  for (int j = 0; j < m.size(); ++j)
    for (int i = 0; i < m.size(); ++i) {
      const Eigen::Vector2i g = m.origin() + Eigen::Vector2i(i, j);
      const Eigen::Vector2d p = m.center(g);
      if (p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1) d[m.slot(g)] = v;
    }
}

double min_clearance(const Path& p, const Eigen::Vector2d& c) {
  double d = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& q : p.points) d = std::min(d, (q - c).norm());
  return d;
}

Path plan(const grid::GridMap& m, MapVariant v, const Eigen::Vector2d& start, const Eigen::Vector2d& goal) {
  PlannerConfig c;
  CostGrid g = cost_from_grid(m, v, start, c);
  inflate(g, c);
  return plan_path(g, start, goal, c);
}

}  // namespace

TEST(Planner, GoesAroundATrunk) {
  grid::GridMap m = flat_grid();
  const Eigen::Vector2d trunk(0.0, 0.0);
  set_disc(m, grid::layer::kObstacle, trunk, 0.25, 1.f);
  set_disc(m, grid::layer::kMerged, trunk, 0.25, 3.f);  // the trunk keeps its elevation in the merged map
  const Path p = plan(m, MapVariant::Merged, {-4.0, 0.0}, {4.0, 0.0});
  ASSERT_TRUE(p.reaches_goal);
  // Clears the trunk by its radius plus the inflation (0.25 + 0.75 m, less half a diagonal cell).
  EXPECT_GT(min_clearance(p, trunk), 0.25 + 0.75 - 0.15);
  // And does not wander: at most 30 % longer than the straight line.
  double len = 0.0;
  for (std::size_t k = 1; k < p.points.size(); ++k) len += (p.points[k] - p.points[k - 1]).norm();
  EXPECT_LT(len, 1.3 * 8.0);
}

TEST(Planner, DrivesThroughGrassTheMergedGridCallsTraversable) {
  grid::GridMap m = flat_grid();
  // A 0.6 m grass band across the trail, 3 m deep and 30 m wide: the elevation map sees a wall, the
  // merged map took the ground there (ON §IV-F), no obstacle.
  set_band(m, grid::layer::kElevation, -1.5, 1.5, -10.0, 10.0, 0.6f);
  const Path merged = plan(m, MapVariant::Merged, {-4.0, 0.0}, {4.0, 0.0});
  EXPECT_TRUE(merged.reaches_goal);
  EXPECT_LT(merged.cost, 1.2 * 8.0 / 0.2);  // straight through: ~50 cells of cost 1
  const Path elevation = plan(m, MapVariant::Elevation, {-4.0, 0.0}, {4.0, 0.0});
  EXPECT_FALSE(elevation.reaches_goal);
  // The geometric planner's best is the band's near edge (minus the inflation).
  EXPECT_LT(elevation.points.back().x(), -1.5 - 0.75 + 0.2);
}

TEST(Planner, StopsBeforeAWall) {
  grid::GridMap m = flat_grid();
  set_band(m, grid::layer::kObstacle, 1.0, 1.4, -10.0, 10.0, 1.f);
  set_band(m, grid::layer::kMerged, 1.0, 1.4, -10.0, 10.0, 2.f);
  PlannerConfig c;
  const Path p = plan(m, MapVariant::Merged, {-4.0, 0.0}, {4.0, 0.0});
  ASSERT_FALSE(p.reaches_goal);
  const double end_x = p.points.back().x();
  EXPECT_LT(end_x, 1.0 - c.inflation_m + 1e-9);
  EXPECT_GT(end_x, 1.0 - c.inflation_m - 0.45);  // as close as the inflation lets it

  // Driven: the follower brings the platform to rest before the wall and it stays there.
  PlatformState s;
  s.x = -4.0;
  for (int k = 0; k < 300; ++k) s = step(s, pursue(p, s, c), c.platform, 0.1);
  EXPECT_LT(s.x + 0.5 * 1.5, 1.0);  // the front of a 1.5 m footprint short of the wall
  EXPECT_GT(s.x, end_x - 0.5);
  EXPECT_NEAR(s.v, 0.0, 1e-9);
}

TEST(Planner, FollowerTracksTheDetour) {
  grid::GridMap m = flat_grid();
  const Eigen::Vector2d trunk(0.0, 0.0);
  set_disc(m, grid::layer::kObstacle, trunk, 0.25, 1.f);
  PlannerConfig c;
  const Path p = plan(m, MapVariant::Merged, {-4.0, 0.0}, {4.0, 0.0});
  PlatformState s;
  s.x = -4.0;
  double closest = 1e9;
  for (int k = 0; k < 400; ++k) {
    s = step(s, pursue(p, s, c), c.platform, 0.05);
    closest = std::min(closest, (s.xy() - trunk).norm());
  }
  EXPECT_NEAR(s.x, 4.0, 0.3);
  EXPECT_NEAR(s.y, 0.0, 0.3);
  EXPECT_GT(closest, 0.25 + 0.6);  // half the footprint width clear of the trunk
}
