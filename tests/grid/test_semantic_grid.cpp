// Hand-made scenes for the semantic grid (issue 9 acceptance): grass over flat ground is
// flattened in the merged map, a trunk stays an obstacle, a branch above robot height is removed
// and one below is kept; plus the min-height / mean-filter ground and log-odds rules.
#include <array>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sylva/core/classes.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/grid/layers.hpp"
#include "sylva/grid/semantic_grid.hpp"

using namespace sylva;
using namespace sylva::grid;

namespace {

const Eigen::Vector3d kSensor(0, 0, 1.0);

void add(PointCloud& c, double x, double y, double z, SemanticClass k) {
  c.xyz.emplace_back(x, y, z);
  c.label.push_back(id(k));
}

// Flat ground z = 0 over [-6, 6]^2 sampled every 5 cm, grass tufts over x in [1, 3]
// (returns spread over 0..0.4 m, 1 in 4 reaching the ground), a trunk at (-3, 0), a branch over
// y = 3 at height `high`, and one over y = -3 at height `low`.
PointCloud scene(std::mt19937& rng, double high, double low) {
  PointCloud c;
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, 0.005);
  for (double x = -6; x <= 6; x += 0.05)
    for (double y = -6; y <= 6; y += 0.05) {
      if (std::hypot(x + 3, y) < 0.2) continue;  // inside the trunk
      const bool grass = x > 1 && x < 3 && std::abs(y) < 1.5;
      if (grass && u(rng) > 0.25)
        add(c, x, y, 0.05 + 0.35 * u(rng), SemanticClass::Grass);
      else
        add(c, x, y, noise(rng), SemanticClass::Ground);
    }
  for (double z = 0; z < 4; z += 0.03)
    for (double a = 0; a < 2 * M_PI; a += 0.2)
      add(c, -3 + 0.2 * std::cos(a), 0.2 * std::sin(a), z, SemanticClass::Stem);
  for (double x = -1; x <= 1; x += 0.02)
    for (double a = 0; a < 2 * M_PI; a += 0.6) {
      add(c, x, 3 + 0.04 * std::cos(a), high + 0.04 * std::sin(a), SemanticClass::Canopy);
      add(c, x, -3 + 0.04 * std::cos(a), low + 0.04 * std::sin(a), SemanticClass::Stem);
    }
  return c;
}

// n scans of `c` from kSensor, the robot standing at the origin.
void feed(SemanticGrid& grid, const PointCloud& c, int n = 1) {
  for (int k = 0; k < n; ++k) grid.integrate(c, kSensor), grid.update({0, 0, 0});
}

float cell(const SemanticGrid& grid, const char* layer, double x, double y) {
  const GridMap& m = grid.map();
  return m.data(m.layer(layer))[m.slot(m.lattice({x, y}))];
}

struct Scene {
  GridConfig config;
  SemanticGrid grid;
  explicit Scene(int steps, double high = 1.6, double low = 0.7) : grid(make_config(), 1.1) {
    std::mt19937 rng(7);
    for (int k = 0; k < steps; ++k) {
      grid.integrate(scene(rng, high, low), kSensor);
      grid.update(Eigen::Vector3d(0, 0, 0));
    }
  }
  static GridConfig make_config() {
    GridConfig c;
    c.length = 16.0;
    return c;
  }
  float at(const char* layer, double x, double y) const { return cell(grid, layer, x, y); }
};

}  // namespace

TEST(SemanticGrid, GrassOverFlatGroundIsFlattened) {
  const Scene r(3);
  int raised = 0, cells = 0;
  for (double x = 1.25; x < 2.8; x += 0.1)
    for (double y = -1.25; y < 1.3; y += 0.1) {
      ++cells;
      raised += r.at(layer::kElevation, x, y) > 0.2f;  // the baseline sees the grass tops
      EXPECT_NEAR(r.at(layer::kMerged, x, y), 0.0, 0.06) << x << " " << y;
      EXPECT_NEAR(r.at(layer::kGround, x, y), 0.0, 0.06) << x << " " << y;
      EXPECT_EQ(r.at(layer::kObstacle, x, y), 0.f);
      EXPECT_LT(r.at(layer::kSlopeMerged, x, y), 20.0 * M_PI / 180.0) << x << " " << y;
    }
  EXPECT_GT(raised, cells / 2);
  // The grass is the obstacle-sector class of these cells; ground and grass are traversable.
  EXPECT_EQ(r.at(layer::kObstacleClass, 2.0, 0.0), float(id(SemanticClass::Grass)));
}

TEST(SemanticGrid, TrunkStaysAnObstacle) {
  const Scene r(3);
  for (double a = 0; a < 2 * M_PI; a += 0.5) {
    const double x = -3 + 0.19 * std::cos(a), y = 0.19 * std::sin(a);
    EXPECT_EQ(r.at(layer::kObstacle, x, y), 1.f) << a;
    EXPECT_EQ(r.at(layer::kObstacleClass, x, y), float(id(SemanticClass::Stem)));
    // The merged map keeps the trunk as high as the elevation map has it.
    EXPECT_EQ(r.at(layer::kMerged, x, y), r.at(layer::kElevation, x, y));
    EXPECT_GT(r.at(layer::kMerged, x, y), 1.0f);
  }
  EXPECT_EQ(r.at(layer::kObstacle, -2.0, 0.0), 0.f);  // bare ground next to it
}

TEST(SemanticGrid, BranchAboveRobotHeightRemovedBelowKept) {
  const Scene r(3, /*high=*/1.6, /*low=*/0.7);
  for (double x = -0.9; x <= 0.9; x += 0.3) {
    // Above the robot (1.1 m): sky, the elevation map shows it, the merged map does not.
    EXPECT_EQ(r.at(layer::kSky, x, 3.0), 1.f) << x;
    EXPECT_EQ(r.at(layer::kObstacle, x, 3.0), 0.f) << x;
    EXPECT_GT(r.at(layer::kElevation, x, 3.0), 1.4f) << x;
    EXPECT_NEAR(r.at(layer::kMerged, x, 3.0), 0.0, 0.06) << x;
    // Below the robot: an obstacle, kept.
    EXPECT_EQ(r.at(layer::kObstacle, x, -3.0), 1.f) << x;
    EXPECT_GT(r.at(layer::kMerged, x, -3.0), 0.6f) << x;
  }
}

TEST(SemanticGrid, UnobservedCellsStayUnknownAndObstaclesClearOverTime) {
  SemanticGrid grid(Scene::make_config(), 1.1);
  auto at = [&](const char* l, double x, double y) { return cell(grid, l, x, y); };
  PointCloud c;
  for (double x = 0; x < 1; x += 0.05)
    for (double y = 0; y < 1; y += 0.05) add(c, x, y, 0.0, SemanticClass::Ground);
  PointCloud person = c;
  for (double z = 0.2; z < 1.0; z += 0.05) add(person, 0.52, 0.52, z, SemanticClass::Dynamic);
  feed(grid, person);
  EXPECT_TRUE(std::isnan(at(layer::kGround, 5.0, 5.0)));
  EXPECT_TRUE(std::isnan(at(layer::kElevation, 5.0, 5.0)));
  EXPECT_EQ(at(layer::kObstacle, 0.52, 0.52), 1.f);
  // The person walks away: one scan without it keeps the cell, p_miss clears it within 2 s.
  feed(grid, c);
  EXPECT_EQ(at(layer::kObstacle, 0.52, 0.52), 1.f);
  feed(grid, c, 20);
  EXPECT_EQ(at(layer::kObstacle, 0.52, 0.52), 0.f);
}

TEST(Layers, ClassLogOddsArgmaxAndSectors) {
  std::vector<float> a(1, 0.f), b(1, 0.f);
  float* L[2] = {a.data(), b.data()};
  const float n1[2] = {3, 1};  // p = 0.75, 0.25
  accumulate_class_log_odds(L, 0, n1, 2, 0.02, 40);
  EXPECT_NEAR(a[0], std::log(3.0), 1e-5);
  EXPECT_NEAR(b[0], -std::log(3.0), 1e-5);
  const float n2[2] = {0, 5};  // p clamped to 0.02 / 0.98
  accumulate_class_log_odds(L, 0, n2, 2, 0.02, 40);
  EXPECT_EQ(argmax_class(L, 0, 2), 1);
  EXPECT_EQ(sector_of(0.05, 0.1, 1.1, 3.0), Sector::Ground);
  EXPECT_EQ(sector_of(0.5, 0.1, 1.1, 3.0), Sector::Obstacle);
  EXPECT_EQ(sector_of(1.5, 0.1, 1.1, 3.0), Sector::Sky);
  EXPECT_EQ(sector_of(3.5, 0.1, 1.1, 3.0), Sector::Above);
}

TEST(Layers, CircularMeanFilterIgnoresUnknownCells) {
  GridMap m(0.1, 20);
  const int src = m.add_layer("src", NAN), dst = m.add_layer("dst", NAN);
  m.data(src)[m.slot(10, 10)] = 1.f;
  m.data(src)[m.slot(12, 10)] = 3.f;   // within 0.25 m
  m.data(src)[m.slot(13, 10)] = 100.f;  // 0.3 m: outside
  circular_mean_filter(m, src, dst, 0.25);
  EXPECT_FLOAT_EQ(m.data(dst)[m.slot(10, 10)], 2.f);
  EXPECT_TRUE(std::isnan(m.data(dst)[m.slot(11, 10)]));  // unobserved stays unknown
}

TEST(SemanticGrid, UnlabelledReturnsFollowTheClassLayer) {
  // Camera semantics: points outside the image have class 0. A cell the camera once saw as a
  // stem stays an obstacle on LiDAR returns alone; one it saw as grass does not become one.
  SemanticGrid grid(Scene::make_config(), 1.1);
  auto at = [&](const char* l, double x, double y) { return cell(grid, l, x, y); };
  auto scan = [&](SemanticClass seen) {
    PointCloud c;
    for (double x = 0; x < 2; x += 0.05)
      for (double y = 0; y < 1; y += 0.05) add(c, x, y, 0.0, SemanticClass::Ground);
    for (double z = 0.2; z < 0.9; z += 0.05) {
      add(c, 0.52, 0.52, z, seen);
      add(c, 1.52, 0.52, z, seen == SemanticClass::Unknown ? seen : SemanticClass::Grass);
    }
    return c;
  };
  feed(grid, scan(SemanticClass::Stem));
  feed(grid, scan(SemanticClass::Unknown), 30);
  EXPECT_EQ(at(layer::kObstacle, 0.52, 0.52), 1.f);
  EXPECT_EQ(at(layer::kObstacle, 1.52, 0.52), 0.f);
  EXPECT_EQ(at(layer::kObstacleClass, 1.52, 0.52), float(id(SemanticClass::Grass)));
}

TEST(SemanticGrid, OverhangSeenBeforeItsGroundIsRemovedLowOneKept) {
  // Start of a run: branches are seen while the ground below them is still inside the LiDAR's
  // blind ring, so a branch is its cell's lowest return: it becomes the ground and falls in the
  // ground sector, and the sky layer gets no hit. Later only the ground is seen. The elevation map keeps the branch tops; the merged map drops the one
  // higher than the robot (1.1 m) and keeps the one below it (unlabelled, as outside the camera).
  SemanticGrid grid(Scene::make_config(), 1.1);
  auto at = [&](const char* l, double x, double y) { return cell(grid, l, x, y); };
  PointCloud branches;
  for (double x = 2.0; x < 3.0; x += 0.02) {
    add(branches, x, 1.02, 1.5, SemanticClass::Unknown);
    add(branches, x, -0.98, 0.9, SemanticClass::Unknown);
  }
  feed(grid, branches);
  EXPECT_NEAR(at(layer::kGround, 2.5, 1.02), 1.5, 0.01);
  PointCloud ground;
  for (double x = 1.0; x < 4.0; x += 0.05)
    for (double y = -2.0; y < 2.0; y += 0.05) add(ground, x, y, 0.0, SemanticClass::Unknown);
  feed(grid, ground, 5);
  for (double x = 2.05; x < 2.95; x += 0.1) {
    EXPECT_EQ(at(layer::kSky, x, 1.02), 0.f) << x;  // the sky layer never saw it
    EXPECT_GT(at(layer::kElevation, x, 1.02), 1.4f) << x;
    EXPECT_NEAR(at(layer::kMerged, x, 1.02), 0.0, 0.03) << x;
    EXPECT_GT(at(layer::kElevation, x, -0.98), 0.8f) << x;
    EXPECT_GT(at(layer::kMerged, x, -0.98), 0.8f) << x;  // below robot height: no evidence to drop it
  }
}

TEST(SemanticGrid, FreeSpaceClearsAPersonWhoLeftNotAHangingBranch) {
  // Camera semantics, both outside the image (class 0): a person standing at (2.05, 0.05) and a
  // branch hanging at 0.9-1.0 m over (1.55, 0.35), three scans. Then neither returns (the person
  // walked on, the branch is occluded) while beams from the sensor to the ground beyond cross both
  // cells: through the person's height band, but below the branch.
  auto run = [](bool free_space) {
    GridConfig config = Scene::make_config();
    config.free_space = free_space;
    SemanticGrid grid(config, 1.1);
    PointCloud ground;
    for (double x = 0.5; x < 4.0; x += 0.02)
      for (double y = -0.5; y < 1.0; y += 0.02) add(ground, x, y, 0.0, SemanticClass::Unknown);
    PointCloud first = ground;
    for (double z = 0.1; z < 1.0; z += 0.03) add(first, 2.05, 0.05, z, SemanticClass::Unknown);
    for (double z = 0.9; z < 1.0; z += 0.02) add(first, 1.55, 0.35, z, SemanticClass::Unknown);
    feed(grid, first, 3);
    auto at = [&](const char* l, double x, double y) { return cell(grid, l, x, y); };
    EXPECT_EQ(at(layer::kObstacle, 2.05, 0.05), 1.f);
    EXPECT_EQ(at(layer::kObstacle, 1.55, 0.35), 1.f);
    feed(grid, ground, 10);
    return std::array<float, 3>{at(layer::kObstacle, 2.05, 0.05), at(layer::kObstacle, 1.55, 0.35),
                                at(layer::kClearance, 2.05, 0.05)};
  };
  const auto with = run(true), without = run(false);
  EXPECT_EQ(with[0], 0.f);     // cleared within 1 s
  EXPECT_EQ(with[2], 1.f);     // and marked clear for the merge
  EXPECT_EQ(with[1], 1.f);     // the branch stays: nothing passed through it
  EXPECT_EQ(without[0], 1.f);  // p_miss alone takes longer
}

TEST(SemanticGrid, ReturnsAboveRobotHeightDoNotClearTheObstacleSector) {
  // A trunk seen once low, then only above robot height (its lower part hidden, as at range):
  // returns in the sky sector say nothing about the obstacle sector, so the cell stays an obstacle.
  SemanticGrid grid(Scene::make_config(), 1.1);
  auto at = [&](const char* l, double x, double y) { return cell(grid, l, x, y); };
  auto scan = [](double z0, double z1) {
    PointCloud c;
    for (int i = 0; i < 24; ++i)  // 5 cm spacing, off the cell borders; none in the trunk's cell
      for (int j = 0; j < 24; ++j)
        if (!(i / 2 == 5 && j / 2 == 5)) add(c, 0.025 + 0.05 * i, 0.025 + 0.05 * j, 0.0, SemanticClass::Ground);
    for (double z = z0; z < z1; z += 0.05) add(c, 0.55, 0.55, z, SemanticClass::Stem);
    return c;
  };
  feed(grid, scan(0.2, 1.0));
  EXPECT_EQ(at(layer::kObstacle, 0.55, 0.55), 1.f);
  feed(grid, scan(1.5, 2.0), 30);
  EXPECT_EQ(at(layer::kObstacle, 0.55, 0.55), 1.f);
}

TEST(SemanticGrid, LeavesTheCameraClassesClearEvidenceFromBeforeItSawThem) {
  // Hanging leaves at 0.6-0.9 m over (0.55, 0.55), first outside the camera (class 0: provisional
  // obstacle hits), then classed canopy: evidence against a rigid obstacle (p_soft), which clears
  // the cell within 1.5 s; p_miss alone would not. A trunk the camera classes stem in 2 of 3
  // scans and canopy (leaves in front) in the third stays an obstacle, and so does one classed stem
  // from the start and then canopy for 15 scans: classed evidence is not provisional.
  auto run = [](double p_soft) {
    GridConfig config = Scene::make_config();
    config.p_soft = p_soft;
    SemanticGrid grid(config, 1.1);
    auto at = [&](double x, double y) { return cell(grid, layer::kObstacle, x, y); };
    auto scan = [](SemanticClass leaves, SemanticClass trunk, SemanticClass classed) {
      PointCloud c;
      for (int i = 0; i < 40; ++i)
        for (int j = 0; j < 24; ++j) add(c, 0.025 + 0.05 * i, 0.025 + 0.05 * j, 0.0, SemanticClass::Ground);
      for (double z = 0.6; z < 0.9; z += 0.05) add(c, 0.55, 0.55, z, leaves);
      for (double z = 0.2; z < 0.9; z += 0.05) add(c, 1.55, 0.55, z, trunk);
      for (double z = 0.2; z < 0.9; z += 0.05) add(c, 0.55, 0.95, z, classed);
      return c;
    };
    feed(grid, scan(SemanticClass::Unknown, SemanticClass::Unknown, SemanticClass::Stem), 10);
    EXPECT_EQ(at(0.55, 0.55), 1.f);
    for (int k = 0; k < 15; ++k)
      feed(grid, scan(SemanticClass::Canopy, k % 3 == 2 ? SemanticClass::Canopy : SemanticClass::Stem,
                      SemanticClass::Canopy));
    return std::array<float, 3>{at(0.55, 0.55), at(1.55, 0.55), at(0.55, 0.95)};
  };
  const auto with = run(GridConfig().p_soft), without = run(0.5);
  EXPECT_EQ(with[0], 0.f);
  EXPECT_EQ(with[1], 1.f);
  EXPECT_EQ(with[2], 1.f);
  EXPECT_EQ(without[0], 1.f);
}

TEST(SemanticGrid, ProvisionalHitsUnderAGroundThatDropsAreLifted) {
  // Start of a run, ground inside the LiDAR's blind ring: leaves at 1.3-1.5 m over x in [2, 3] are
  // their cells' lowest returns, so the ground sits on them and their upper returns are class-less
  // obstacle hits. Once the ground (z = 0) is seen, every one of those returns is above robot height:
  // the cells were an overhang, not an obstacle. A branch at 0.9-1.0 m seen the same way stays.
  SemanticGrid grid(Scene::make_config(), 1.1);
  auto at = [&](const char* l, double x, double y) { return cell(grid, l, x, y); };
  PointCloud start;
  for (double x = 2.01; x < 3.0; x += 0.02)
    for (double z = 0.0; z < 0.2; z += 0.02) {
      add(start, x, 0.52, 1.3 + z, SemanticClass::Unknown);
      add(start, x, -0.48, 0.8 + z, SemanticClass::Unknown);
    }
  feed(grid, start, 5);
  EXPECT_EQ(at(layer::kObstacle, 2.55, 0.52), 1.f);
  EXPECT_EQ(at(layer::kObstacle, 2.55, -0.48), 1.f);
  PointCloud later = start;
  for (double x = 1.01; x < 4.0; x += 0.05)
    for (double y = -1.98; y < 2.0; y += 0.05) add(later, x, y, 0.0, SemanticClass::Unknown);
  feed(grid, later, 3);
  for (double x = 2.05; x < 2.95; x += 0.1) {
    EXPECT_EQ(at(layer::kObstacle, x, 0.52), 0.f) << x;
    EXPECT_NEAR(at(layer::kMerged, x, 0.52), 0.0, 0.03) << x;
    EXPECT_EQ(at(layer::kObstacle, x, -0.48), 1.f) << x;
    EXPECT_GT(at(layer::kMerged, x, -0.48), 0.8f) << x;
  }
}

TEST(SemanticGrid, FreeSpaceBandIsThePersonsHeightNotItsLastReturn) {
  // A person (0.1-1.0 m, class 0) for three scans, then a scan with only an arm's return at 0.95 m
  // as it walks on, then only the ground: the beams must cross the body's whole height band, not
  // the arm's single height, for the cell to clear.
  SemanticGrid grid(Scene::make_config(), 1.1);
  auto at = [&](double x, double y) { return cell(grid, layer::kObstacle, x, y); };
  PointCloud ground;
  for (double x = 0.5; x < 4.0; x += 0.02)
    for (double y = -0.5; y < 1.0; y += 0.02) add(ground, x, y, 0.0, SemanticClass::Unknown);
  PointCloud person = ground, arm = ground;
  for (double z = 0.1; z < 1.0; z += 0.03) add(person, 2.05, 0.05, z, SemanticClass::Unknown);
  add(arm, 2.05, 0.05, 0.95, SemanticClass::Unknown);
  feed(grid, person, 3);
  feed(grid, arm);
  EXPECT_EQ(at(2.05, 0.05), 1.f);
  feed(grid, ground, 15);  // 1.5 s; p_miss alone needs 5 s
  EXPECT_EQ(at(2.05, 0.05), 0.f);
}

TEST(SemanticGrid, GroundStaysBelowItsCellsLowestReturn) {
  // A log 0.13 m high lies over x in [1.5, 1.8) (only its top is seen, the ground beside it at 0);
  // the cell in front of it holds ground returns and one class-less return of the log's side at
  // 0.11 m. The log's top cells raise the mean filter; the cell's own ground returns say its ground
  // is at 0, so that return is 0.11 m above it, an obstacle hit (over unknown_min_height).
  SemanticGrid grid(Scene::make_config(), 1.1);
  PointCloud c;
  for (double x = 0.025; x < 3.0; x += 0.05)
    for (double y = 0.025; y < 1.0; y += 0.05) add(c, x, y, x >= 1.5 && x < 1.8 ? 0.13 : 0.0, SemanticClass::Unknown);
  add(c, 1.46, 0.45, 0.11, SemanticClass::Unknown);
  feed(grid, c, 3);
  for (double x = 0.05; x < 3.0; x += 0.1)
    for (double y = 0.05; y < 1.0; y += 0.1)
      EXPECT_LE(cell(grid, layer::kGround, x, y), cell(grid, layer::kGroundMin, x, y) + 1e-6f) << x << " " << y;
  EXPECT_NEAR(cell(grid, layer::kGround, 1.45, 0.45), 0.0, 1e-3);
  EXPECT_EQ(cell(grid, layer::kObstacle, 1.45, 0.45), 1.f);
  EXPECT_EQ(cell(grid, layer::kObstacle, 1.25, 0.45), 0.f);
}
