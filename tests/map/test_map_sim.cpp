// The map on simulated OS1-64 scans: voxel for voxel against OctoMap (the peer, same
// parameters), and the walking person of the simulator leaving no occupied voxels once the
// space it crossed is observed free again (issue 6).
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <set>

#include <octomap/OcTree.h>

#include "sylva/core/classes.hpp"
#include "sylva/map/vdb_map.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/scene.hpp"
#include "sylva/sim/world.hpp"

namespace sm = sylva::map;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::Vector3i;

namespace {

struct SimFixture : ::testing::Test {
  static inline std::unique_ptr<sylva::sim::World> world;
  static inline std::unique_ptr<sylva::sim::Scene> scene;
  static void SetUpTestSuite() {
    sylva::sim::WorldConfig cfg;
    cfg.size_m = 70.0;
    cfg.walking_person = true;
    cfg.seed = 4;
    world = std::make_unique<sylva::sim::World>(sylva::sim::generate_world(cfg));
    scene = std::make_unique<sylva::sim::Scene>(*world);
  }
  static void TearDownTestSuite() {
    scene.reset();
    world.reset();
  }
  // A static OS1-64 on the trail, 1 m above the ground, `along` metres from where the person's
  // footpath crosses it. Returns the world-frame points (float coordinates) and labels.
  static sylva::PointCloud scan_at(double t, double along, Vector3d& origin) {
    const auto& p = world->people.front();
    const Vector2d mid = 0.5 * (p.a + p.b), n = (p.b - p.a).normalized(), tangent(-n.y(), n.x());
    const Vector2d xy = mid + along * tangent;
    origin = Vector3d(xy.x(), xy.y(), world->terrain.height(xy.x(), xy.y()) + 1.0);
    const sylva::SE3 T(sylva::SO3(), origin);
    scene->set_time(t + 0.05);
    sylva::PointCloud c = sylva::sim::simulate_scan(*scene, sylva::sim::lidar_model("os1-64"),
                                                    [&](double) { return T; }, t, 11 + std::uint64_t(t * 100));
    for (auto& q : c.xyz) q = (T * q).cast<float>().cast<double>();
    origin = origin.cast<float>().cast<double>();
    return c;
  }
};

Vector2d person_xy(double t) {
  return SimFixture::world->people.front().pose_at(t, SimFixture::world->terrain).translation().head<2>();
}

}  // namespace

TEST_F(SimFixture, SameVoxelStatesAsOctoMap) {
  sm::MapConfig c;  // 0.1 m, OctoMap's parameters; 12 m and every 5th point to keep OctoMap quick
  c.max_range = 12.0;
  sm::VdbMap map(c);
  octomap::OcTree tree(c.voxel_size);
  tree.setProbHit(c.prob_hit);
  tree.setProbMiss(c.prob_miss);
  tree.setClampingThresMin(c.clamp_min);
  tree.setClampingThresMax(c.clamp_max);
  for (double along : {-6.0, -5.0, -4.2}) {
    Vector3d o;
    const sylva::PointCloud full = scan_at(30.0, along, o);
    std::vector<Vector3d> pts;
    for (std::size_t i = 0; i < full.size(); i += 5) pts.push_back(full.xyz[i]);
    map.integrate(pts, o);
    octomap::Pointcloud pc;
    for (const auto& q : pts) pc.push_back(float(q.x()), float(q.y()), float(q.z()));
    tree.insertPointCloud(pc, octomap::point3d(float(o.x()), float(o.y()), float(o.z())), c.max_range);
  }
  std::size_t same = 0, differ = 0, logodds_off = 0;
  map.for_each_known([&](const Vector3i& k, std::int16_t l) {
    const octomap::OcTreeNode* n = tree.search(octomap::OcTreeKey(std::uint16_t(k.x() + 32768),
                                                                  std::uint16_t(k.y() + 32768),
                                                                  std::uint16_t(k.z() + 32768)));
    if (!n) return void(++differ);
    const bool occ = l > 0;
    (occ == tree.isNodeOccupied(n) ? same : differ) += 1;
    logodds_off += std::abs(double(l) / sm::kLogOddsScale - n->getLogOdds()) > 2e-3;
  });
  std::size_t octo_voxels = 0;
  tree.expand();  // pruned nodes into voxels
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) ++octo_voxels;
  ASSERT_GT(same, 50000u);
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(logodds_off, 0u);
  EXPECT_EQ(octo_voxels, map.num_known());
}

TEST_F(SimFixture, WalkingPersonLeavesNoOccupiedVoxels) {
  const double along = 5.0;
  sm::VdbMap map;
  std::set<std::array<int, 3>> dynamic_hits, static_hits, late_dynamic;
  auto collect = [&](const sylva::PointCloud& scan, bool late) {
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const Vector3i k = map.key(scan.xyz[i]);
      const std::array<int, 3> a{k.x(), k.y(), k.z()};
      if (scan.label[i] == sylva::id(sylva::SemanticClass::Dynamic)) (late ? late_dynamic : dynamic_hits).insert(a);
      else static_hits.insert(a);
    }
  };
  // Phase 1: the person crosses the trail in front of the sensor (every 0.4 s).
  const auto& person = world->people.front();
  const double t_mid = 0.5 * (person.b - person.a).norm() / person.speed;
  std::size_t person_points = 0;
  std::set<std::array<int, 3>> ever_occupied;  // person voxels occupied right after a scan
  for (double t = t_mid - 1.8; t <= t_mid + 1.8; t += 0.4) {
    Vector3d o;
    const sylva::PointCloud scan = scan_at(t, along, o);
    collect(scan, false);
    map.integrate(scan.xyz, o);
    for (std::size_t i = 0; i < scan.size(); ++i) {
      if (scan.label[i] != sylva::id(sylva::SemanticClass::Dynamic)) continue;
      ++person_points;
      const Vector3i k = map.key(scan.xyz[i]);
      if (map.state(k) == sm::VoxelState::Occupied) ever_occupied.insert({k.x(), k.y(), k.z()});
    }
  }
  ASSERT_GT(person_points, 1000u) << "the sensor should see the person";
  // Voxels only the person occupied (never a static point) and that the map held as occupied.
  std::vector<Vector3i> person_voxels;
  for (const auto& a : dynamic_hits)
    if (!static_hits.count(a) && ever_occupied.count(a)) person_voxels.emplace_back(a[0], a[1], a[2]);
  ASSERT_GT(person_voxels.size(), 200u) << "the map should hold the person while it is there";
  std::size_t occupied_after_crossing = 0;  // where it was seen last
  for (const Vector3i& k : person_voxels) occupied_after_crossing += map.state(k) == sm::VoxelState::Occupied;

  // Phase 2: the person is 6+ m down its footpath; the sensor keeps scanning (every 0.2 s).
  std::map<std::array<int, 3>, int> observed_free;
  const int late_scans = 10;
  for (int j = 0; j < late_scans; ++j) {
    const double t = t_mid + 5.5 + 0.2 * j;
    ASSERT_GT((person_xy(t) - person_xy(t_mid)).norm(), 6.0);
    Vector3d o;
    const sylva::PointCloud scan = scan_at(t, along, o);
    collect(scan, true);
    map.integrate(scan.xyz, o);
    sm::VdbMap single;  // what this scan alone says about the person's voxels
    single.integrate(scan.xyz, o);
    for (const Vector3i& k : person_voxels)
      if (single.state(k) == sm::VoxelState::Free) ++observed_free[{k.x(), k.y(), k.z()}];
  }
  // Every person voxel seen free in at least 9 of the 10 late scans is no longer occupied
  // (9 misses undo even a saturated voxel: 3.48 - 9 x 0.405 < 0), and most of them were seen.
  // (The person's voxels that no later ray crosses, e.g. against the sky, stay occupied, as in OctoMap.)
  std::size_t seen = 0, still_occupied = 0, occupied_total = 0;
  for (const Vector3i& k : person_voxels) {
    if (late_dynamic.count({k.x(), k.y(), k.z()})) continue;
    const bool occupied = map.state(k) == sm::VoxelState::Occupied;
    occupied_total += occupied;
    if (observed_free[{k.x(), k.y(), k.z()}] < late_scans - 1) continue;
    ++seen;
    still_occupied += occupied;
  }
  EXPECT_GT(double(seen), 0.8 * double(person_voxels.size()));
  EXPECT_EQ(still_occupied, 0u);
  std::printf("person: %zu voxels occupied while it passed, %zu after the crossing, %zu observed free again, "
              "%zu of those still occupied; %zu occupied at the end (not observed free)\n",
              person_voxels.size(), occupied_after_crossing, seen, still_occupied, occupied_total);
}
