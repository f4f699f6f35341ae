// Procedural world (issue 3): determinism, stand statistics, terrain limits, the trail,
// and analytic ray casting through sim::Scene on small hand-made worlds.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <vector>

#include "sylva/sim/scene.hpp"
#include "sylva/sim/world.hpp"

namespace sylva::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Small tile: fast to generate, still holds the 150 m trail (it loops).
WorldConfig small_config(std::uint64_t seed = 7) {
  WorldConfig c;
  c.seed = seed;
  c.size_m = 100.0;
  return c;
}

// Flat terrain z = 0 over [-75, 75]^2 (3 x 3 samples, 75 m cells), nothing else.
World flat_world() {
  World w;
  w.terrain.origin = Eigen::Vector2d(-75, -75);
  w.terrain.cell = 75.0;
  w.terrain.nx = w.terrain.ny = 3;
  w.terrain.z.assign(9, 0.f);
  return w;
}

// Byte comparison field by field (struct padding is unspecified).
template <class T>
bool same_bytes(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}
bool same(const Cone& a, const Cone& b) {
  return same_bytes(a.p0, b.p0) && same_bytes(a.p1, b.p1) && same_bytes(a.r0, b.r0) && same_bytes(a.r1, b.r1) &&
         a.label == b.label;
}
bool same(const Disc& a, const Disc& b) {
  return same_bytes(a.center, b.center) && same_bytes(a.normal, b.normal) && same_bytes(a.radius, b.radius) &&
         a.label == b.label;
}
bool same(const Sphere& a, const Sphere& b) {
  return same_bytes(a.center, b.center) && same_bytes(a.radius, b.radius) && a.label == b.label;
}
bool same(const Mesh& a, const Mesh& b) {
  if (a.label != b.label || a.vertices.size() != b.vertices.size() || a.triangles.size() != b.triangles.size())
    return false;
  for (std::size_t i = 0; i < a.vertices.size(); ++i)
    if (!same_bytes(a.vertices[i], b.vertices[i])) return false;
  for (std::size_t i = 0; i < a.triangles.size(); ++i)
    if (!same_bytes(a.triangles[i], b.triangles[i])) return false;
  return true;
}
template <class T>
bool same_all(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!same(a[i], b[i])) return false;
  return true;
}

bool identical(const World& a, const World& b) {
  return a.terrain.nx == b.terrain.nx && a.terrain.ny == b.terrain.ny &&
         std::memcmp(a.terrain.z.data(), b.terrain.z.data(), a.terrain.z.size() * sizeof(float)) == 0 &&
         same_all(a.cones, b.cones) && same_all(a.discs, b.discs) && same_all(a.spheres, b.spheres) &&
         same_all(a.meshes, b.meshes) && a.people.size() == b.people.size() && a.trails == b.trails;
}

// Max slope (deg) of a heightfield from central differences over +-k samples.
double max_slope_deg(const Heightfield& hf, const std::vector<float>& z, int k) {
  double g2 = 0;
  for (int iy = k; iy + k < hf.ny; ++iy)
    for (int ix = k; ix + k < hf.nx; ++ix) {
      const double gx = (z[iy * hf.nx + ix + k] - z[iy * hf.nx + ix - k]) / (2 * k * hf.cell);
      const double gy = (z[(iy + k) * hf.nx + ix] - z[(iy - k) * hf.nx + ix]) / (2 * k * hf.cell);
      g2 = std::max(g2, gx * gx + gy * gy);
    }
  return std::atan(std::sqrt(g2)) * 180 / kPi;
}

// Box filter of half-width r samples (separable), to remove micro-relief.
std::vector<float> box_smooth(const Heightfield& hf, int r) {
  std::vector<float> a = hf.z, b(a.size());
  for (int pass = 0; pass < 2; ++pass) {
    for (int iy = 0; iy < hf.ny; ++iy)
      for (int ix = 0; ix < hf.nx; ++ix) {
        double s = 0;
        int n = 0;
        for (int k = -r; k <= r; ++k) {
          const int jx = pass == 0 ? ix + k : ix, jy = pass == 0 ? iy : iy + k;
          if (jx < 0 || jy < 0 || jx >= hf.nx || jy >= hf.ny) continue;
          s += a[jy * hf.nx + jx];
          ++n;
        }
        b[iy * hf.nx + ix] = float(s / n);
      }
    std::swap(a, b);
  }
  return a;
}

double polyline_length(const std::vector<Eigen::Vector2d>& p) {
  double L = 0;
  for (std::size_t i = 1; i < p.size(); ++i) L += (p[i] - p[i - 1]).norm();
  return L;
}

// ---------------------------------------------------------------------------

// Samples of every primitive but grass inside the driving corridor (trail_width - 0.6 m wide)
// lower than `below` above the terrain.
int blocked_in_corridor(const World& w, double trail_width, double below) {
  auto corridor = [&](const Eigen::Vector3f& p) {
    return w.trail_distance(p.x(), p.y()) < trail_width / 2 - 0.3 && p.z() - w.terrain.height(p.x(), p.y()) < below;
  };
  int blocked = 0;
  for (const auto& k : w.cones) {
    if (k.label == id(SemanticClass::Grass)) continue;
    for (float f = 0; f <= 1.0f; f += 0.125f) blocked += corridor(k.p0 + f * (k.p1 - k.p0));
  }
  for (const auto& d : w.discs) blocked += d.label != id(SemanticClass::Grass) && corridor(d.center);
  for (const auto& s : w.spheres) blocked += corridor(s.center);
  for (const auto& m : w.meshes)
    for (const auto& v : m.vertices) blocked += corridor(v);
  return blocked;
}

TEST(Heightfield, BilinearPlaneNormalAndClamp) {
  Heightfield hf;
  hf.origin = Eigen::Vector2d(-2, -1);
  hf.cell = 0.5;
  hf.nx = 9, hf.ny = 5;
  for (int iy = 0; iy < hf.ny; ++iy)
    for (int ix = 0; ix < hf.nx; ++ix)
      hf.z.push_back(float(1.0 + 0.1 * (hf.origin.x() + ix * hf.cell) + 0.2 * (hf.origin.y() + iy * hf.cell)));
  EXPECT_NEAR(hf.height(0.3, 0.7), 1.0 + 0.03 + 0.14, 1e-6);
  EXPECT_NEAR(hf.height(2.0, 1.0), 1.0 + 0.2 + 0.2, 1e-6);    // last sample
  EXPECT_NEAR(hf.height(10.0, -5.0), 1.0 + 0.2 - 0.2, 1e-6);  // clamped to the corner
  const Eigen::Vector3d n = hf.normal(0.3, 0.7), want = Eigen::Vector3d(-0.1, -0.2, 1).normalized();
  EXPECT_LT((n - want).norm(), 1e-6);
  Heightfield empty;
  EXPECT_EQ(empty.height(1, 2), 0.0);
  EXPECT_EQ(empty.normal(1, 2), Eigen::Vector3d::UnitZ());
}

TEST(World, TrailDistance) {
  World w;
  w.trails.push_back({{0, 0}, {10, 0}, {10, 10}});
  EXPECT_NEAR(w.trail_distance(5, 3), 3.0, 1e-12);
  EXPECT_NEAR(w.trail_distance(13, 5), 3.0, 1e-12);
  EXPECT_NEAR(w.trail_distance(-3, -4), 5.0, 1e-12);
  EXPECT_TRUE(std::isinf(World{}.trail_distance(0, 0)));
}

TEST(WalkingPerson, WalksBackAndForthOnTheTerrain) {
  World w = flat_world();
  for (float& z : w.terrain.z) z = 2.0f;
  WalkingPerson p;
  p.a = {0, 0}, p.b = {10, 0}, p.speed = 2.0;
  const SE3 t0 = p.pose_at(0.0, w.terrain), t1 = p.pose_at(2.5, w.terrain), t2 = p.pose_at(7.5, w.terrain);
  EXPECT_LT((t0.translation() - Eigen::Vector3d(0, 0, 2)).norm(), 1e-9);
  EXPECT_LT((t1.translation() - Eigen::Vector3d(5, 0, 2)).norm(), 1e-9);
  EXPECT_LT((t2.translation() - Eigen::Vector3d(5, 0, 2)).norm(), 1e-9);  // on the way back
  EXPECT_LT((t1.rotation() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX()).norm(), 1e-9);
  EXPECT_LT((t2.rotation() * Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitX()).norm(), 1e-9);
  EXPECT_LT((t2.rotation() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 1e-9);  // upright
  EXPECT_LT((p.pose_at(10.0, w.terrain).translation() - t0.translation()).norm(), 1e-9);          // period 2L/speed
}

TEST(GenerateWorld, DeterministicAndSeedDependent) {
  WorldConfig c = small_config();
  c.walking_person = true;
  const World a = generate_world(c), b = generate_world(c);
  EXPECT_TRUE(identical(a, b));
  c.seed = 8;
  const World d = generate_world(c);
  EXPECT_FALSE(identical(a, d));
  EXPECT_FALSE(a.cones.empty());
}

TEST(GenerateWorld, StandStatistics) {
  for (double density : {300.0, 1500.0}) {
    WorldConfig c = small_config(11);
    c.stems_per_ha = density;
    const World w = generate_world(c);
    const double half = c.size_m / 2;
    int inside = 0;
    double dbh_mean = 0;
    for (const TreeInfo& t : w.trees) {
      if (std::abs(t.base.x()) <= half && std::abs(t.base.y()) <= half) ++inside;
      EXPECT_GE(t.dbh, c.dbh_min_m);
      EXPECT_LE(t.dbh, c.dbh_max_m);
      EXPECT_GE(w.trail_distance(t.base.x(), t.base.y()), c.trail_width_m / 2 + t.dbh / 2) << "stem on the trail";
      EXPECT_GT(t.height, 2.0);
      EXPECT_LE(t.height, 35.0);
      EXPECT_GE(t.crown_base, 0.3 * t.height - 1e-9);
      EXPECT_LE(t.crown_base, 0.6 * t.height + 1e-9);
      EXPECT_NEAR(t.base.z(), w.terrain.height(t.base.x(), t.base.y()), 1e-6);
      dbh_mean += t.dbh;
    }
    dbh_mean /= double(w.trees.size());
    const double per_ha = inside / (c.size_m * c.size_m / 1e4);
    std::printf("  stems_per_ha %.0f: %.0f stems/ha, mean dbh %.3f m\n", density, per_ha, dbh_mean);
    EXPECT_NEAR(per_ha, density, 0.15 * density);
    EXPECT_LT(dbh_mean, 0.5 * (c.dbh_min_m + c.dbh_max_m));  // skewed to small stems
  }
}

TEST(GenerateWorld, SlopeCapped) {
  // Without micro-relief the heightfield is the large-scale relief itself.
  WorldConfig c = small_config(3);
  c.micro_relief_m = 0.0;
  c.relief_amplitude_m = 12.0;
  c.max_slope_deg = 12.0;
  c.stems_per_ha = c.shrubs_per_ha = 0;
  const World w = generate_world(c);
  const double s = max_slope_deg(w.terrain, w.terrain.z, 1);
  EXPECT_LE(s, 12.0 + 0.5);
  EXPECT_GE(s, 9.0) << "the cap should be active for a 12 m relief on 100 m";
  // With micro-relief: the large-scale part (box-smoothed over 5 m) over 2 m baselines.
  const WorldConfig d = small_config(3);
  const World v = generate_world(d);
  const int k = int(std::lround(1.0 / v.terrain.cell));
  const double sv = max_slope_deg(v.terrain, box_smooth(v.terrain, int(std::lround(2.5 / v.terrain.cell))), k);
  std::printf("  max slope %.1f deg (cap 12), default %.1f deg (cap %.0f)\n", s, sv, d.max_slope_deg);
  EXPECT_LE(sv, d.max_slope_deg + 2.0);
  // Micro-relief has roughly the requested std (the residual after smoothing).
  const std::vector<float> sm = box_smooth(v.terrain, 2);
  double s2 = 0;
  for (std::size_t i = 0; i < sm.size(); ++i) s2 += (v.terrain.z[i] - sm[i]) * (v.terrain.z[i] - sm[i]);
  const double rough = std::sqrt(s2 / double(sm.size()));
  EXPECT_GT(rough, 0.1 * d.micro_relief_m);
  EXPECT_LT(rough, 1.5 * d.micro_relief_m);
}

TEST(GenerateWorld, TrailIsLongInsideAndDrivable) {
  for (double size : {100.0, 200.0}) {
    WorldConfig c = small_config(5);
    c.size_m = size;
    c.stems_per_ha = c.shrubs_per_ha = 0;
    c.grass_cover = 0;
    const World w = generate_world(c);
    ASSERT_FALSE(w.trails.empty());
    const auto& t = w.trails[0];
    const double half = size / 2;
    EXPECT_GE(polyline_length(t), 150.0);
    EXPECT_LT((t.front() - Eigen::Vector2d(-half + 20, 0)).norm(), 1e-9);
    EXPECT_GT((t[5] - t[0]).normalized().x(), 0.8);  // heads +x
    for (const auto& trail : w.trails)
      for (const auto& p : trail) {
        EXPECT_LE(std::abs(p.x()), half - 15 + 1e-9);
        EXPECT_LE(std::abs(p.y()), half - 15 + 1e-9);
      }
    // Flattened across: the surface at +-0.4 w from the centre line differs little
    // (95th percentile: at crossings the other trail's grade shows up as cross-fall).
    std::vector<double> fall;
    for (std::size_t i = 1; i + 1 < t.size(); ++i) {
      const Eigen::Vector2d d = (t[i + 1] - t[i - 1]).normalized(), n(-d.y(), d.x());
      const Eigen::Vector2d l = t[i] + 0.4 * c.trail_width_m * n, r = t[i] - 0.4 * c.trail_width_m * n;
      fall.push_back(std::abs(w.terrain.height(l.x(), l.y()) - w.terrain.height(r.x(), r.y())));
    }
    std::sort(fall.begin(), fall.end());
    const double p95 = fall[fall.size() * 95 / 100];
    std::printf("  size %.0f: trail %.0f m, %zu trails, cross-fall over %.1f m: p95 %.3f m, max %.3f m\n", size,
                polyline_length(t), w.trails.size(), 0.8 * c.trail_width_m, p95, fall.back());
    if (size >= 200) {
      EXPECT_LT(p95, 0.06);
      EXPECT_LT(fall.back(), 0.12);  // no self-crossings here; the main trail wins the junction
    } else {
      EXPECT_LT(p95, 0.15);  // a 150 m trail loops over itself on a 100 m tile: creases where it crosses
    }
  }
}

TEST(GenerateWorld, EveryClassPresentAndOverhangsExist) {
  WorldConfig c = small_config(9);
  c.walking_person = true;
  const World w = generate_world(c);
  std::set<std::uint16_t> labels;
  for (const auto& k : w.cones) labels.insert(k.label);
  for (const auto& d : w.discs) labels.insert(d.label);
  for (const auto& s : w.spheres) labels.insert(s.label);
  for (const auto& m : w.meshes) labels.insert(m.label);
  ASSERT_EQ(w.people.size(), 1u);
  for (const auto& k : w.people[0].body) labels.insert(k.label);
  EXPECT_GT(w.terrain.nx, 1);  // ground
  for (SemanticClass cls : {SemanticClass::Grass, SemanticClass::Shrub, SemanticClass::Stem, SemanticClass::Canopy,
                            SemanticClass::Rock, SemanticClass::Deadwood, SemanticClass::Dynamic})
    EXPECT_TRUE(labels.count(id(cls))) << class_name(id(cls));
  EXPECT_FALSE(labels.count(id(SemanticClass::Unknown)));
  EXPECT_FALSE(labels.count(id(SemanticClass::Sky)));

  // Branches over the trail centre strip at 1-2.5 m above the surface.
  double trail_len = 0;
  for (const auto& t : w.trails) trail_len += polyline_length(t);
  int over = 0;
  for (const auto& k : w.cones) {
    if (k.label == id(SemanticClass::Grass)) continue;
    const Eigen::Vector3d m = 0.5 * (k.p0 + k.p1).cast<double>();
    if (w.trail_distance(m.x(), m.y()) < c.trail_width_m / 4) {
      const double z = m.z() - w.terrain.height(m.x(), m.y());
      if (z > 0.9 && z < 2.9) ++over;
    }
  }
  const double expected = c.overhanging_branches_per_100m * trail_len / 100;
  std::printf("  %d branch segments over the trail centre (%.0f branches expected)\n", over, expected);
  EXPECT_GE(over, 0.5 * expected);

  // The driving corridor is clear below 0.9 m of everything but grass (the overhanging branches
  // are higher).
  EXPECT_EQ(blocked_in_corridor(w, c.trail_width_m, 0.9), 0);

  // The person walks where the platform drives.
  const auto& p = w.people[0];
  EXPECT_NEAR((p.b - p.a).norm(), 20.0, 1e-9);
  EXPECT_LT(w.trail_distance(0.5 * (p.a.x() + p.b.x()), 0.5 * (p.a.y() + p.b.y())), 0.5);
}

TEST(GenerateWorld, TrailClearanceIsKeptForTheRobot) {
  // The ugv-trail preset cuts its trail for a 1.1 m robot (clearance 1.2 m): nothing but grass
  // within the driving corridor below the clearance (leaves 5 cm below it), while branches still
  // reach over the trail above it, for the sky layer to remove.
  WorldConfig c = small_config(9);
  c.trail_clearance_m = 1.2;
  c.overhanging_branches_per_100m = 12;
  const World w = generate_world(c);
  EXPECT_EQ(blocked_in_corridor(w, c.trail_width_m, c.trail_clearance_m - 0.06), 0);
  int over = 0;
  for (const auto& k : w.cones) {
    if (k.label == id(SemanticClass::Grass)) continue;
    const Eigen::Vector3f m = 0.5f * (k.p0 + k.p1);
    const double z = m.z() - w.terrain.height(m.x(), m.y());
    over += w.trail_distance(m.x(), m.y()) < c.trail_width_m / 4 && z > 1.2 && z < 3.0;
  }
  EXPECT_GT(over, 10);
}

TEST(GenerateWorld, GrassPatchesAndPrimitivesOnTheGround) {
  for (double cover : {0.2, 0.6}) {
    WorldConfig c = small_config(13);
    c.grass_cover = cover;
    const World w = generate_world(c);
    // Tufts (one vertical grass disc each) per 1 m cell, off the trail and within 40 m of it.
    const int n = int(c.size_m);
    std::vector<int> tufts(std::size_t(n) * n, 0);
    for (const auto& d : w.discs)
      if (d.label == id(SemanticClass::Grass)) {
        const int i = std::clamp(int(d.center.x() + c.size_m / 2), 0, n - 1),
                  j = std::clamp(int(d.center.y() + c.size_m / 2), 0, n - 1);
        tufts[std::size_t(j) * n + i]++;
        EXPECT_NEAR(std::abs(d.normal.z()), 0.0, 1e-6);  // vertical
        EXPECT_LT(d.center.z() - w.terrain.height(d.center.x(), d.center.y()), 0.35);
      }
    int cells = 0, grassy = 0, on_trail = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = i + 0.5 - c.size_m / 2, y = j + 0.5 - c.size_m / 2, d = w.trail_distance(x, y);
        if (d < c.trail_width_m / 2 - 0.3) on_trail += tufts[std::size_t(j) * n + i];
        if (d < c.trail_width_m / 2 + 1 || d > 40) continue;
        ++cells;
        grassy += tufts[std::size_t(j) * n + i] > 0;
      }
    const double frac = double(grassy) / cells;
    std::printf("  grass_cover %.1f: %.2f of the cells near the trail have tufts, %d tufts on the trail\n", cover, frac,
                on_trail);
    EXPECT_GT(frac, 0.6 * cover);
    EXPECT_LT(frac, 1.4 * cover + 0.05);
    EXPECT_GT(on_trail, 0);
  }
  // Grass blades are thin and short; logs lie on the ground; rocks are partly sunk.
  const World w = generate_world(small_config(13));
  for (const auto& k : w.cones) {
    if (k.label == id(SemanticClass::Grass)) {
      EXPECT_LE(k.r0, 0.005f + 1e-6f);
      EXPECT_LT(k.p1.z() - w.terrain.height(k.p0.x(), k.p0.y()), 0.85);
    } else if (k.label == id(SemanticClass::Deadwood)) {
      const double above =
          0.5 * (k.p0.z() + k.p1.z()) - w.terrain.height(0.5 * (k.p0.x() + k.p1.x()), 0.5 * (k.p0.y() + k.p1.y()));
      EXPECT_GT(above, 0.0);
      EXPECT_LT(above, 1.2 * std::max(k.r0, k.r1) + 0.1);
      EXPECT_GE(k.r0, 0.08f * 0.74f);
      EXPECT_LE(k.r0, 0.3f + 1e-6f);
    }
  }
  ASSERT_FALSE(w.meshes.empty());
  for (const auto& m : w.meshes) {
    EXPECT_EQ(m.label, id(SemanticClass::Rock));
    Eigen::Vector3f lo = m.vertices[0], hi = m.vertices[0];
    for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    const Eigen::Vector3f mid = 0.5f * (lo + hi);
    const double g = w.terrain.height(mid.x(), mid.y());
    EXPECT_LT(lo.z(), g) << "sunk";
    EXPECT_GT(hi.z(), g) << "visible";
    EXPECT_LT((hi - lo).head<2>().maxCoeff(), 1.2f * 1.4f);
  }
}

// ---------------------------------------------------------------------------
// Analytic ray casting.

TEST(Scene, FlatTerrainRange) {
  const World w = flat_world();
  const Scene scene(w);
  const double h = 1.7;
  for (double theta_deg : {0.0, 10.0, 30.0, 45.0, 60.0, 75.0}) {
    const double th = theta_deg * kPi / 180;
    const Eigen::Vector3d dir(std::sin(th) * std::cos(0.3), std::sin(th) * std::sin(0.3), -std::cos(th));
    const Hit hit = scene.intersect({0.5, -0.25, h}, dir, 100.0);
    ASSERT_TRUE(hit.hit) << theta_deg;
    EXPECT_NEAR(hit.range, h / std::cos(th), 1e-4) << theta_deg;
    EXPECT_EQ(hit.label, id(SemanticClass::Ground));
    EXPECT_LT((hit.normal - Eigen::Vector3d::UnitZ()).norm(), 1e-5);
  }
  EXPECT_FALSE(scene.intersect({0, 0, h}, Eigen::Vector3d::UnitZ(), 100.0).hit);
  EXPECT_FALSE(scene.intersect({0, 0, h}, Eigen::Vector3d(0, 0, -1), 1.0).hit);  // beyond max_range
}

TEST(Scene, ConeSphereDisc) {
  World w = flat_world();
  const double d = 7.0;
  Cone c;
  c.p0 = {float(d), 0, 0}, c.p1 = {float(d), 0, 10};
  c.r0 = c.r1 = 0.3f;
  c.label = id(SemanticClass::Stem);
  w.cones.push_back(c);
  Sphere s;
  s.center = {0, -5, 3};
  s.radius = 0.5f;
  s.label = id(SemanticClass::Rock);
  w.spheres.push_back(s);
  Disc k;
  k.center = {0, 6, 2};
  k.normal = {0, -1, 0};
  k.radius = 0.4f;
  k.label = id(SemanticClass::Canopy);
  w.discs.push_back(k);
  const Scene scene(w);

  Hit h = scene.intersect({0, 0, 5}, Eigen::Vector3d::UnitX(), 100.0);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.range, d - 0.3, 1e-3);
  EXPECT_EQ(h.label, id(SemanticClass::Stem));
  EXPECT_LT((h.normal + Eigen::Vector3d::UnitX()).norm(), 1e-3);
  // Off-centre by 0.2 m: chord of the circle.
  h = scene.intersect({0, 0.2, 5}, Eigen::Vector3d::UnitX(), 100.0);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.range, d - std::sqrt(0.3 * 0.3 - 0.2 * 0.2), 1e-3);
  EXPECT_FALSE(scene.intersect({0, 0.31, 5}, Eigen::Vector3d::UnitX(), 100.0).hit);
  EXPECT_FALSE(scene.intersect({0, 0, 5}, -Eigen::Vector3d::UnitX(), 100.0).hit);

  h = scene.intersect({0, 0, 3}, -Eigen::Vector3d::UnitY(), 100.0);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.range, 4.5, 1e-3);
  EXPECT_EQ(h.label, id(SemanticClass::Rock));
  EXPECT_LT((h.normal - Eigen::Vector3d::UnitY()).norm(), 1e-3);

  h = scene.intersect({0.1, 0, 2}, Eigen::Vector3d::UnitY(), 100.0);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.range, 6.0, 1e-3);
  EXPECT_EQ(h.label, id(SemanticClass::Canopy));
  EXPECT_LT((h.normal + Eigen::Vector3d::UnitY()).norm(), 1e-3);
  EXPECT_FALSE(scene.intersect({0.45, 0, 2}, Eigen::Vector3d::UnitY(), 100.0).hit);  // outside the disc radius
}

TEST(Scene, WalkingPersonIsDynamicAndMoves) {
  WorldConfig c;
  c.walking_person = true;
  c.size_m = 100;
  World w = flat_world();
  // The generator's person, moved onto a known straight path.
  WalkingPerson p = generate_world(c).people.at(0);
  p.a = {-5, 3}, p.b = {5, 3}, p.speed = 1.0;
  w.people.push_back(p);
  Scene scene(w);
  // t = 0: at (-5, 3); a ray along +y at torso height from x = -5 hits the body near y = 3.
  Hit h = scene.intersect({-5, 0, 1.2}, Eigen::Vector3d::UnitY(), 50.0);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.label, id(SemanticClass::Dynamic));
  EXPECT_NEAR(h.range, 3.0 - 0.25, 0.1);  // the arm, ~0.25-0.3 m from the body axis
  EXPECT_GT(h.normal.dot(-Eigen::Vector3d::UnitY()), 0.5);
  EXPECT_FALSE(scene.intersect({0, 0, 1.2}, Eigen::Vector3d::UnitY(), 50.0).hit);
  // Head top at ~1.75 m.
  h = scene.intersect({-5, 3, 3.0}, -Eigen::Vector3d::UnitZ(), 50.0);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.label, id(SemanticClass::Dynamic));
  EXPECT_NEAR(3.0 - h.range, 1.75, 0.03);
  scene.set_time(5.0);  // now at (0, 3)
  EXPECT_FALSE(scene.intersect({-5, 0, 1.2}, Eigen::Vector3d::UnitY(), 50.0).hit);
  h = scene.intersect({0, 0, 1.2}, Eigen::Vector3d::UnitY(), 50.0);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.label, id(SemanticClass::Dynamic));
  EXPECT_NEAR(h.range, 3.0 - 0.25, 0.1);
}

// The default 200 x 200 m world: counts and scene build time (printed), a few sanity checks.
TEST(GenerateWorld, DefaultWorldCountsAndBuildTime) {
  WorldConfig c;
  c.walking_person = true;
  auto t0 = std::chrono::steady_clock::now();
  const World w = generate_world(c);
  const double gen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t0 = std::chrono::steady_clock::now();
  const Scene scene(w);
  const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::map<std::uint16_t, std::array<std::size_t, 4>> per;  // cones, discs, spheres, triangles
  for (const auto& k : w.cones) per[k.label][0]++;
  for (const auto& d : w.discs) per[d.label][1]++;
  for (const auto& s : w.spheres) per[s.label][2]++;
  std::size_t tris = 0;
  for (const auto& m : w.meshes) per[m.label][3] += m.triangles.size(), tris += m.triangles.size();
  const std::size_t terrain_tris = 2 * std::size_t(w.terrain.nx - 1) * (w.terrain.ny - 1);
  per[id(SemanticClass::Ground)][3] += terrain_tris;
  std::size_t body = 0;
  for (const auto& p : w.people) body += p.body.size();
  const std::size_t total = w.cones.size() + w.discs.size() + w.spheres.size() + tris + terrain_tris + body;
  std::printf("  default world: %zu trees, %zu trails (%.0f m), %zu rocks, %zu people\n", w.trees.size(),
              w.trails.size(), polyline_length(w.trails[0]), w.meshes.size(), w.people.size());
  for (const auto& [label, n] : per)
    std::printf("  %-9s cones %8zu  discs %8zu  spheres %6zu  triangles %8zu\n", class_name(label), n[0], n[1], n[2],
                n[3]);
  std::printf("  total %zu primitives; generate %.2f s, scene build %.2f s\n", total, gen_s, build_s);
  EXPECT_LT(total, 2'500'000u);

  // A horizontal ring of rays at 1 m from the trail start: mostly stems, shrubs, grass far enough out.
  const Eigen::Vector2d s = w.trails[0][0];
  const Eigen::Vector3d o(s.x(), s.y(), w.terrain.height(s.x(), s.y()) + 1.0);
  std::map<std::uint16_t, int> hist;
  int hits = 0;
  for (int i = 0; i < 3600; ++i) {
    const double a = 2 * kPi * i / 3600, el = (i % 40 - 20) * kPi / 180;
    const Hit h = scene.intersect(o, {std::cos(el) * std::cos(a), std::cos(el) * std::sin(a), std::sin(el)}, 100.0);
    if (h.hit) ++hits, hist[h.label]++;
  }
  std::printf("  3600 rays from the trail start, el -20..19 deg: %d hits:", hits);
  for (const auto& [label, n] : hist) std::printf(" %s %d", class_name(label), n);
  std::printf("\n");
  EXPECT_GT(hist[id(SemanticClass::Stem)], 100);
  EXPECT_GT(hist[id(SemanticClass::Ground)], 100);
}

}  // namespace
}  // namespace sylva::sim
