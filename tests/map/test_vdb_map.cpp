// The VDB occupancy + traversability map (D4.4 §4) against analytic cases and a brute-force
// dense reference ray caster that shares no code with src/map.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <set>

#include <tbb/global_control.h>

#include "sylva/core/error.hpp"
#include "sylva/core/classes.hpp"
#include "sylva/map/traversability.hpp"
#include "sylva/map/vdb_map.hpp"

namespace sm = sylva::map;
using Eigen::Vector3d;
using Eigen::Vector3i;
using Key = std::array<int, 3>;

namespace {

Key key_of(const Vector3d& p, double res) {
  return {int(std::floor(p.x() / res)), int(std::floor(p.y() / res)), int(std::floor(p.z() / res))};
}

// Voxels whose interior the segment o -> e crosses, by testing every voxel of the bounding box
// (slab test in long double). Ambiguous voxels (the segment only grazes an edge or corner
// within tol) are reported separately.
void brute_force_ray(const Vector3d& o, const Vector3d& e, double res, std::set<Key>& crossed, std::set<Key>& grazed) {
  const Key a = key_of(o, res), b = key_of(e, res);
  const long double tol = 1e-9L;
  for (int x = std::min(a[0], b[0]) - 1; x <= std::max(a[0], b[0]) + 1; ++x)
    for (int y = std::min(a[1], b[1]) - 1; y <= std::max(a[1], b[1]) + 1; ++y)
      for (int z = std::min(a[2], b[2]) - 1; z <= std::max(a[2], b[2]) + 1; ++z) {
        long double t0 = 0.0L, t1 = 1.0L;
        const int k[3] = {x, y, z};
        for (int i = 0; i < 3; ++i) {
          const long double lo = (long double)k[i] * res, hi = lo + res, d = (long double)e[i] - o[i];
          if (std::fabs((double)d) < 1e-15) {
            if (o[i] < lo || o[i] >= hi) t0 = 2.0L;
            continue;
          }
          long double ta = (lo - o[i]) / d, tb = (hi - o[i]) / d;
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
        }
        if (t1 - t0 > tol * 1e3L) crossed.insert({x, y, z});
        else if (t1 - t0 > -tol * 1e3L) grazed.insert({x, y, z});
      }
}

// A dense reference map: per scan the set of hit voxels and the set of crossed voxels (the
// origin's voxel and all voxels the ray enters before its end's voxel), hit beats miss, float
// log-odds with clamping, as D4.4 §4.2 / OctoMap define it.
struct ReferenceMap {
  double res;
  std::map<Key, float> logodds;
  std::set<Key> ambiguous;  // a grazing ray may or may not have marked these
  void integrate(const std::vector<Vector3d>& pts, const Vector3d& o, const sm::MapConfig& c) {
    std::set<Key> hits, free;
    for (const Vector3d& p : pts) {
      const Key kp = key_of(p, res), ko = key_of(o, res);
      hits.insert(kp);
      if (kp == ko) continue;
      std::set<Key> crossed, grazed;
      brute_force_ray(o, p, res, crossed, grazed);
      crossed.insert(ko);
      crossed.erase(kp);
      grazed.erase(kp);
      free.insert(crossed.begin(), crossed.end());
      ambiguous.insert(grazed.begin(), grazed.end());
    }
    for (const Key& k : free)
      if (!hits.count(k)) {
        float& l = logodds[k];
        l = std::max(l + float(sylva::log_odds(c.prob_miss)), float(sylva::log_odds(c.clamp_min)));
      }
    for (const Key& k : hits) {
      float& l = logodds[k];
      l = std::min(l + float(sylva::log_odds(c.prob_hit)), float(sylva::log_odds(c.clamp_max)));
    }
  }
};

sm::VoxelState ref_state(const ReferenceMap& r, const Key& k) {
  const auto it = r.logodds.find(k);
  if (it == r.logodds.end()) return sm::VoxelState::Unknown;
  return it->second > 0 ? sm::VoxelState::Occupied : sm::VoxelState::Free;
}

// Random short rays from one origin (endpoints in float, as the map casts them).
std::vector<Vector3d> random_points(std::mt19937& rng, const Vector3d& o, int n, double max_len) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), len(0.05, max_len);
  std::vector<Vector3d> pts;
  while (int(pts.size()) < n) {
    Vector3d d(u(rng), u(rng), u(rng));
    if (d.norm() > 1.0 || d.norm() < 1e-3) continue;
    const Vector3d p = o + d.normalized() * len(rng);
    pts.emplace_back(double(float(p.x())), double(float(p.y())), double(float(p.z())));
  }
  return pts;
}

Vector3i vk(const Key& k) { return {k[0], k[1], k[2]}; }

}  // namespace

TEST(VdbMap, SingleRayAnalytic) {
  sm::VdbMap map;  // 0.1 m, OctoMap parameters
  const Vector3d o(0.05, 0.05, 0.05), p(1.05, 0.05, 0.05);
  const auto st = map.integrate({p}, o);
  EXPECT_EQ(st.hit_voxels, 1u);
  EXPECT_EQ(st.free_voxels, 10u);  // voxels x = 0..9, the end's voxel 10 is the hit
  for (int x = 0; x < 10; ++x) {
    EXPECT_EQ(map.state(Vector3i(x, 0, 0)), sm::VoxelState::Free) << x;
    EXPECT_EQ(*map.occupancy_logodds_fixed(Vector3i(x, 0, 0)), map.miss_update());
  }
  EXPECT_EQ(map.state(Vector3i(10, 0, 0)), sm::VoxelState::Occupied);
  EXPECT_EQ(map.state(Vector3i(11, 0, 0)), sm::VoxelState::Unknown);
  EXPECT_EQ(map.state(Vector3i(5, 1, 0)), sm::VoxelState::Unknown);
  EXPECT_NEAR(map.occupancy_probability(p), 0.7, 1e-3);
  EXPECT_NEAR(map.occupancy_probability(Vector3d(0.55, 0.05, 0.05)), 0.4, 1e-3);
  EXPECT_DOUBLE_EQ(map.occupancy_probability(Vector3d(5, 5, 5)), 0.5);
  EXPECT_EQ(map.num_known(), 11u);
  EXPECT_EQ(map.num_occupied(), 1u);
  // Fixed point: round(l * 2048) of OctoMap's log-odds.
  EXPECT_EQ(map.hit_update(), std::int16_t(std::lround(std::log(0.7 / 0.3) * 2048)));
  EXPECT_EQ(map.miss_update(), std::int16_t(std::lround(std::log(0.4 / 0.6) * 2048)));
}

TEST(VdbMap, NegativeCoordinatesAndDiagonal) {
  sm::VdbMap map;
  // From (-0.05, -0.05, -0.05) to (-0.35, -0.05, -0.05): voxels -1, -2, -3 free, -4 hit.
  map.integrate({Vector3d(-0.35, -0.05, -0.05)}, Vector3d(-0.05, -0.05, -0.05));
  for (int x = -1; x >= -3; --x) EXPECT_EQ(map.state(Vector3i(x, -1, -1)), sm::VoxelState::Free) << x;
  EXPECT_EQ(map.state(Vector3i(-4, -1, -1)), sm::VoxelState::Occupied);
  EXPECT_EQ(map.num_known(), 4u);
}

TEST(VdbMap, HitBeatsMissAndOneUpdatePerScan) {
  sm::VdbMap map;
  const Vector3d o(0.05, 0.05, 0.05);
  // Ray A ends in voxel (5,0,0); ray B passes through it to (10,0,0). 20 rays share the origin voxel.
  std::vector<Vector3d> pts = {Vector3d(0.55, 0.05, 0.05), Vector3d(1.05, 0.05, 0.05)};
  for (int i = 0; i < 20; ++i) pts.push_back(Vector3d(0.05, 1.05 + 0.1 * i, 0.05));
  map.integrate(pts, o);
  EXPECT_EQ(*map.occupancy_logodds_fixed(Vector3i(5, 0, 0)), map.hit_update());   // hit, no miss
  EXPECT_EQ(*map.occupancy_logodds_fixed(Vector3i(0, 0, 0)), map.miss_update());  // one miss, not 22
  EXPECT_EQ(*map.occupancy_logodds_fixed(Vector3i(0, 5, 0)), map.miss_update());
  // Several points in one voxel: one hit.
  sm::VdbMap m2;
  m2.integrate({Vector3d(0.51, 0.01, 0.01), Vector3d(0.52, 0.02, 0.03), Vector3d(0.59, 0.09, 0.09)}, o);
  EXPECT_EQ(*m2.occupancy_logodds_fixed(Vector3i(5, 0, 0)), m2.hit_update());
}

TEST(VdbMap, ClampsAtOctoMapBounds) {
  sm::VdbMap map;
  const Vector3d o(0.05, 0.05, 0.05);
  for (int s = 0; s < 12; ++s) map.integrate({Vector3d(0.55, 0.05, 0.05)}, o);
  EXPECT_EQ(*map.occupancy_logodds_fixed(Vector3i(5, 0, 0)), map.clamp_max_fixed());
  EXPECT_NEAR(map.occupancy_probability(Vector3d(0.55, 0.05, 0.05)), 0.97, 1e-3);
  EXPECT_EQ(*map.occupancy_logodds_fixed(Vector3i(2, 0, 0)), map.clamp_min_fixed());
  EXPECT_NEAR(map.occupancy_probability(Vector3d(0.25, 0.05, 0.05)), 0.12, 1e-3);
  // Observed free again: 4 misses after saturation bring p below 0.5 (3.48 - 9 * 0.405 < 0).
  for (int s = 0; s < 9; ++s) map.integrate({Vector3d(1.05, 0.05, 0.05)}, o);
  EXPECT_EQ(map.state(Vector3i(5, 0, 0)), sm::VoxelState::Free);
}

TEST(VdbMap, MaxRangeCarvesWithoutHit) {
  sm::MapConfig c;
  c.max_range = 3.0;
  sm::VdbMap map(c);
  map.integrate({Vector3d(5.05, 0.05, 0.05)}, Vector3d(0.05, 0.05, 0.05));
  EXPECT_EQ(map.num_occupied(), 0u);
  EXPECT_EQ(map.state(Vector3i(29, 0, 0)), sm::VoxelState::Free);
  EXPECT_EQ(map.state(Vector3i(31, 0, 0)), sm::VoxelState::Unknown);
  EXPECT_EQ(map.state(Vector3i(50, 0, 0)), sm::VoxelState::Unknown);
  // min_range drops a point entirely.
  sm::MapConfig c2;
  c2.min_range = 1.0;
  sm::VdbMap m2(c2);
  m2.integrate({Vector3d(0.55, 0.05, 0.05)}, Vector3d(0.05, 0.05, 0.05));
  EXPECT_EQ(m2.num_known(), 0u);
}

TEST(VdbMap, MatchesBruteForceReferenceOverScans) {
  std::mt19937 rng(7);
  sm::MapConfig c;
  sm::VdbMap map(c);
  ReferenceMap ref{c.voxel_size, {}, {}};
  const Vector3d origins[3] = {{0.013, -0.021, 0.3}, {0.41, 0.17, 0.33}, {-0.3, 0.52, 0.25}};
  for (const Vector3d& o : origins) {
    const std::vector<Vector3d> pts = random_points(rng, o, 1500, 1.6);
    map.integrate(pts, o);
    ref.integrate(pts, o, c);
  }
  std::size_t same = 0, differ = 0, differ_unexplained = 0;
  std::set<Key> seen;
  map.for_each_known([&](const Vector3i& k, std::int16_t) {
    const Key key{k.x(), k.y(), k.z()};
    seen.insert(key);
    if (map.state(k) == ref_state(ref, key)) ++same;
    else ++differ, differ_unexplained += !ref.ambiguous.count(key);
  });
  for (const auto& [key, l] : ref.logodds)
    if (!seen.count(key)) ++differ, differ_unexplained += !ref.ambiguous.count(key);
  ASSERT_GT(same, 10000u);
  EXPECT_EQ(differ_unexplained, 0u) << differ << " of " << same + differ << " differ";
  EXPECT_LE(double(differ) / double(same + differ), 1e-3);
  // Log-odds agree with the float reference to fixed-point rounding.
  std::size_t checked = 0;
  for (const auto& [key, l] : ref.logodds) {
    const auto v = map.occupancy_logodds_fixed(vk(key));
    if (!v || ref.ambiguous.count(key)) continue;
    EXPECT_NEAR(double(*v) / sm::kLogOddsScale, l, 3e-3);
    ++checked;
  }
  EXPECT_GT(checked, 10000u);
}

TEST(VdbMap, DeterministicForAnyThreadCount) {
  std::mt19937 rng(3);
  const Vector3d o(0.2, 0.1, 1.0);
  std::vector<std::vector<Vector3d>> scans;
  std::vector<std::vector<float>> logits;
  std::uniform_real_distribution<float> ul(-4.0f, 4.0f);
  for (int s = 0; s < 3; ++s) {
    scans.push_back(random_points(rng, o + Vector3d(0.3 * s, 0, 0), 20000, 8.0));
    std::vector<float> l(scans.back().size());
    for (float& x : l) x = ul(rng);
    logits.push_back(l);
  }
  auto build = [&](int threads) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    sm::VdbMap map;
    for (int s = 0; s < 3; ++s) map.integrate(scans[s], o + Vector3d(0.3 * s, 0, 0), logits[s]);
    std::vector<std::tuple<int, int, int, int, float>> dump;
    for (const auto& v : map.occupied_voxels())
      dump.emplace_back(v.key.x(), v.key.y(), v.key.z(), 0, v.p_traversability);
    map.for_each_known([&](const Vector3i& k, std::int16_t l) { dump.emplace_back(k.x(), k.y(), k.z(), l, 0.f); });
    return dump;
  };
  const auto one = build(1), two = build(2), four = build(4);
  EXPECT_GT(one.size(), 100000u);
  EXPECT_TRUE(one == two);
  EXPECT_TRUE(one == four);
}

TEST(VdbMap, TraversabilityIsMeanLogitPerScanSummedOverScans) {
  sm::VdbMap map;
  const Vector3d o(0.05, 0.05, 0.05);
  const Vector3d a(0.51, 0.01, 0.01), b(0.58, 0.07, 0.02), far(0.05, 0.05, 1.05);
  // Scan 1: two points in one voxel with logits 2 and -1 -> mean 0.5 (eq. 19).
  map.integrate({a, b, far}, o, {2.0f, -1.0f, NAN});
  EXPECT_NEAR(*map.traversability_probability(a), 1.0 / (1.0 + std::exp(-0.5)), 1e-6);
  EXPECT_FALSE(map.traversability_probability(far).has_value());  // NaN: no score fused
  EXPECT_FALSE(map.traversability_probability(Vector3d(0.25, 0.05, 0.05)).has_value());
  // Scan 2: logit -1.5 -> 0.5 - 1.5 = -1 (eq. 18 with p0 = 0.5), p by eq. 20.
  map.integrate({a}, o, {-1.5f});
  EXPECT_NEAR(*map.traversability_probability(a), 1.0 / (1.0 + std::exp(1.0)), 1e-6);
  EXPECT_FALSE(map.traversable(a));
  map.integrate({a}, o, {3.0f});
  EXPECT_TRUE(map.traversable(a));
  // Queries over the occupied voxels.
  const auto occ = map.occupied_voxels();
  ASSERT_EQ(occ.size(), 2u);
  EXPECT_THROW(map.integrate({a}, o, {1.0f, 2.0f}), sylva::Error);
}

TEST(VdbMap, ClassScores) {
  EXPECT_EQ(*sylva::traversability_target(1), 1.0f);
  EXPECT_EQ(*sylva::traversability_target(2), 0.8f);
  EXPECT_EQ(*sylva::traversability_target(3), 0.8f);
  EXPECT_EQ(*sylva::traversability_target(4), 0.0f);
  EXPECT_EQ(*sylva::traversability_target(8), 0.0f);
  EXPECT_FALSE(sylva::traversability_target(0));
  EXPECT_FALSE(sylva::traversability_target(9));
  EXPECT_NEAR(sm::score_logit(1.0, 0.99), std::log(99.0), 1e-5);
  EXPECT_NEAR(sm::score_logit(0.8, 0.99), std::log(4.0), 1e-5);
  const auto l = sm::score_logits({std::nanf(""), 1.0f, 0.0f}, 0.99);
  EXPECT_TRUE(std::isnan(l[0]));
  EXPECT_GT(l[1], 4.0f);
  EXPECT_LT(l[2], -4.0f);
}

TEST(VdbMap, SaveLoadRoundTrip) {
  std::mt19937 rng(5);
  sm::MapConfig c;
  c.voxel_size = 0.05;
  c.max_range = 4.0;
  sm::VdbMap map(c);
  const Vector3d o(0.1, 0.2, 0.3);
  const auto pts = random_points(rng, o, 5000, 6.0);
  std::vector<float> logits(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) logits[i] = float(i % 7) - 3.0f;
  map.integrate(pts, o, logits);
  const std::string path = (std::filesystem::temp_directory_path() / "sylva_test_map.vdb").string();
  map.save(path);
  const sm::VdbMap back = sm::VdbMap::load(path);
  EXPECT_EQ(back.config().voxel_size, 0.05);
  EXPECT_EQ(back.config().max_range, 4.0);
  EXPECT_EQ(back.num_known(), map.num_known());
  std::size_t mismatches = 0;
  map.for_each_known([&](const Vector3i& k, std::int16_t l) { mismatches += back.occupancy_logodds_fixed(k) != l; });
  EXPECT_EQ(mismatches, 0u);
  const auto a = map.occupied_voxels(), b = back.occupied_voxels();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].key, b[i].key);
    EXPECT_EQ(a[i].p_traversability, b[i].p_traversability);
  }
  // A loaded map keeps integrating.
  sm::VdbMap again = sm::VdbMap::load(path);
  again.integrate(pts, o, logits);
  map.integrate(pts, o, logits);
  EXPECT_EQ(again.num_occupied(), map.num_occupied());
  // Classified cloud: one point per occupied voxel with p_occ, p_trav, traversable.
  const sylva::PointCloud cloud = sm::classified_cloud(map);
  EXPECT_EQ(cloud.size(), map.num_occupied());
  ASSERT_NE(cloud.extra("p_trav"), nullptr);
  EXPECT_THROW(sm::VdbMap::load(path + ".missing"), sylva::Error);
  std::filesystem::remove(path);
}
