// The map's instruction-set paths (issue 22): the AVX2 and AVX-512 ray walks and leaf updates
// against the scalar ones, byte for byte (occupancy int16 and traversability float of every
// known voxel, step counts), on edge-case rays and on simulated forest scans; and the choice of
// the path (SYLVA_SIMD). A path this CPU lacks is skipped, by name.
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "sim_scans.hpp"
#include "voxel_dump.hpp"
#include "sylva/core/error.hpp"
#include "sylva/map/vdb_map.hpp"

namespace sm = sylva::map;
using Eigen::Vector3d;
using Eigen::Vector3i;

namespace {

struct Built {
  sylva::test::VoxelDump voxels;
  std::vector<std::size_t> stats;  // ray steps, free and hit voxels per scan
};

Built build(sm::SimdPath path, const sm::MapConfig& c, const sylva::test::SimScans& scans) {
  sm::VdbMap map(c);
  map.set_simd(path);
  EXPECT_EQ(map.simd(), path);
  Built b;
  for (std::size_t s = 0; s < scans.points.size(); ++s) {
    const sm::IntegrationStats st = map.integrate(scans.points[s], scans.origins[s], scans.logits[s]);
    b.stats.insert(b.stats.end(), {st.ray_steps, st.free_voxels, st.hit_voxels});
  }
  b.voxels = sylva::test::voxel_dump(map);
  return b;
}

// Random rays plus the cases where ties and rounding decide: axis-parallel rays, exact
// diagonals, ends on voxel faces, negative keys, rays past max_range or inside one voxel.
sylva::test::SimScans edge_case_scans() {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), len(0.05, 8.0), ul(-4.0, 4.0);
  sylva::test::SimScans scans;
  for (int s = 0; s < 6; ++s) {
    const Vector3d o(-0.3 + 0.1 * s, 0.2, s % 2 ? 0.0 : 0.05);  // on voxel faces every other scan
    std::vector<Vector3d> pts;
    while (pts.size() < 4000) {
      const Vector3d d(u(rng), u(rng), u(rng));
      if (d.norm() <= 1.0 && d.norm() > 1e-3) pts.push_back(o + d.normalized() * len(rng));
    }
    for (int a = 0; a < 3; ++a)
      for (double l : {-2.35, -0.1, 0.1, 0.3, 1.0, 7.5}) {
        Vector3d p = o;
        p[a] += l;
        pts.push_back(p);
        pts.push_back(o + Vector3d(l, l, a == 0 ? l : -l));
      }
    pts.push_back(o + Vector3d(0.01, 0.01, 0.01));
    for (int i = 0; i < 200; ++i)
      pts.emplace_back(0.1 * int(rng() % 80) - 4.0, 0.1 * int(rng() % 80) - 4.0, 0.1 * int(rng() % 20) - 1.0);
    std::vector<float> logits;
    for (Vector3d& p : pts) p = p.cast<float>().cast<double>(), logits.push_back(float(ul(rng)));
    scans.points.push_back(pts);
    scans.origins.push_back(o.cast<float>().cast<double>());
    scans.logits.push_back(logits);
  }
  return scans;
}

class SimdPaths : public ::testing::TestWithParam<sm::SimdPath> {
 protected:
  void SetUp() override {
    if (!sm::simd_supported(GetParam()))
      GTEST_SKIP() << "no " << sm::to_string(GetParam()) << " on this CPU: the " << sm::to_string(GetParam())
                   << " path is not tested here";
  }
};

}  // namespace

TEST_P(SimdPaths, SameMapAsScalarOnEdgeCaseRays) {
  sm::MapConfig c;
  c.max_range = 6.0;
  const sylva::test::SimScans scans = edge_case_scans();
  const Built simd = build(GetParam(), c, scans), scalar = build(sm::SimdPath::Scalar, c, scans);
  ASSERT_GT(simd.voxels.size(), 100000u);
  EXPECT_TRUE(simd.voxels == scalar.voxels) << simd.voxels.size() << " vs " << scalar.voxels.size() << " known voxels";
  EXPECT_EQ(simd.stats, scalar.stats);
  // Both clamps reached (the leaf updates clamp per lane).
  const sm::VdbMap ref(c);
  std::size_t at_lo = 0, at_hi = 0;
  for (const auto& v : simd.voxels) at_lo += std::get<3>(v) == ref.clamp_min_fixed(), at_hi += std::get<3>(v) == ref.clamp_max_fixed();
  EXPECT_GT(at_lo, 100u);
  EXPECT_GT(at_hi, 0u);
}

TEST_P(SimdPaths, SameMapAsScalarOnSimulatedForestScans) {
  static const sylva::test::SimScans scans = [] {  // one world for both paths
    sylva::sim::WorldConfig w;
    w.size_m = 60.0;
    w.seed = 8;
    return sylva::test::trail_scans(w, "os1-64", {20.0, 21.3, 22.9, 24.0});
  }();
  const sm::MapConfig c;  // 0.1 m, 30 m
  const Built simd = build(GetParam(), c, scans), scalar = build(sm::SimdPath::Scalar, c, scans);
  ASSERT_GT(simd.voxels.size(), 1000000u);
  EXPECT_TRUE(simd.voxels == scalar.voxels) << simd.voxels.size() << " vs " << scalar.voxels.size() << " known voxels";
  EXPECT_EQ(simd.stats, scalar.stats);
}

INSTANTIATE_TEST_SUITE_P(Map, SimdPaths, ::testing::Values(sm::SimdPath::Avx2, sm::SimdPath::Avx512),
                         [](const auto& info) { return std::string(sm::to_string(info.param)); });

TEST(SimdPath, NamesAndEnvironment) {
  for (sm::SimdPath p : {sm::SimdPath::Scalar, sm::SimdPath::Avx2, sm::SimdPath::Avx512})
    EXPECT_EQ(sm::parse_simd_path(sm::to_string(p)), p);
  EXPECT_FALSE(sm::parse_simd_path("sse2"));
  EXPECT_TRUE(sm::simd_supported(sm::SimdPath::Scalar));
  EXPECT_TRUE(sm::simd_supported(sm::best_simd_path()));
  ::setenv("SYLVA_SIMD", "scalar", 1);
  EXPECT_EQ(sm::VdbMap().simd(), sm::SimdPath::Scalar);
  ::setenv("SYLVA_SIMD", "avx512", 1);  // capped at what the CPU runs
  EXPECT_EQ(sm::VdbMap().simd(), sm::best_simd_path());
  ::setenv("SYLVA_SIMD", "auto", 1);
  EXPECT_EQ(sm::VdbMap().simd(), sm::best_simd_path());
  ::setenv("SYLVA_SIMD", "avx-512", 1);  // a typo is an error, not the default path
  EXPECT_THROW(sm::VdbMap(), sylva::Error);
  ::unsetenv("SYLVA_SIMD");
  EXPECT_EQ(sm::VdbMap().simd(), sm::best_simd_path());
  sm::VdbMap m;
  m.set_simd(sm::SimdPath::Avx512);
  EXPECT_EQ(m.simd(), sm::best_simd_path());
}
