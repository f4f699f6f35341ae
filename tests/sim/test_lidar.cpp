#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include <tbb/global_control.h>

#include "sylva/core/error.hpp"
#include "sylva/sim/camera.hpp"
#include "sylva/sim/lidar.hpp"

using namespace sylva;
using namespace sylva::sim;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// Flat ground z = 0 over [-cell, cell]^2 (3 x 3 samples).
World flat_world(double cell = 1000.0) {
  World w;
  w.terrain.origin = {-cell, -cell};
  w.terrain.cell = cell;
  w.terrain.nx = w.terrain.ny = 3;
  w.terrain.z.assign(9, 0.f);
  return w;
}

Cone stem(double x, double y, double r) {
  Cone c;
  c.p0 = Eigen::Vector3f(float(x), float(y), -1.f);
  c.p1 = Eigen::Vector3f(float(x), float(y), 20.f);
  c.r0 = c.r1 = float(r);
  c.label = id(SemanticClass::Stem);
  return c;
}

// A small stand of stems on the flat ground, for edges and occlusions.
World stand_world() {
  World w = flat_world();
  for (int i = 0; i < 12; ++i) {
    const double a = 0.53 * i, d = 3.0 + 1.1 * i;
    w.cones.push_back(stem(d * std::cos(a), d * std::sin(a), 0.1 + 0.03 * i));
  }
  return w;
}

// Exact ideal model: no noise, dropouts or mixed pixels.
LidarModel ideal(const std::string& name) {
  LidarModel m = lidar_model(name);
  m.range_noise_std = 0.0;
  m.dropout = 0.0;
  m.range_by_reflectivity = false;
  m.beam_divergence_rad = 0.0;
  return m;
}

SE3 at(double x, double y, double z, double yaw = 0.0) {
  return SE3(SO3::exp(Eigen::Vector3d(0, 0, yaw)), Eigen::Vector3d(x, y, z));
}

// Column of a spinning model from a sensor-frame azimuth (azimuth = pi - 2 pi c / W).
double column_of(const Eigen::Vector3d& p, int columns) {
  return (kPi - std::atan2(p.y(), p.x())) / (2.0 * kPi / columns);
}

void expect_identical(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.xyz[i], b.xyz[i]) << i;
    ASSERT_EQ(a.intensity[i], b.intensity[i]) << i;
    ASSERT_EQ(a.time[i], b.time[i]) << i;
    ASSERT_EQ(a.ring[i], b.ring[i]) << i;
    ASSERT_EQ(a.label[i], b.label[i]) << i;
  }
}

}  // namespace

TEST(LidarModels, NamesAndSpecs) {
  for (const auto& name : lidar_model_names()) EXPECT_EQ(lidar_model(name).name, name);
  EXPECT_THROW(lidar_model("hdl64"), Error);
  EXPECT_EQ(lidar_model("vlp16").elevation_deg.size(), 16u);
  EXPECT_EQ(lidar_model("os1-64").elevation_deg.size(), 64u);
  EXPECT_EQ(lidar_model("os1-128").elevation_deg.size(), 128u);
  EXPECT_EQ(lidar_model("xt32").elevation_deg.size(), 32u);
  EXPECT_EQ(lidar_model("xt32").columns, 2000);
  EXPECT_EQ(lidar_model("mid360").points_per_scan, 20000);
  EXPECT_EQ(lidar_model("mid360").elevation_deg.size(), 4u);  // emitter lines
  for (const auto& name : {"vlp16", "os1-64", "os1-128", "xt32"}) {
    const auto el = lidar_model(name).elevation_deg;
    EXPECT_TRUE(std::is_sorted(el.begin(), el.end())) << name << ": ring 0 must be the lowest";
  }
}

TEST(Lidar, RangesToPlane) {
  const World w = flat_world();
  const Scene scene(w);
  const double h = 2.0;
  for (const auto& name : {"vlp16", "os1-64"}) {
    const LidarModel m = ideal(name);
    const PointCloud pc = simulate_scan(scene, m, [&](double) { return at(0, 0, h); }, 0.0, 1);
    pc.check_consistent();
    ASSERT_FALSE(pc.empty());
    std::vector<int> per_ring(m.elevation_deg.size(), 0);
    for (std::size_t i = 0; i < pc.size(); ++i) {
      const double el = m.elevation_deg[pc.ring[i]] * kDeg;
      ASSERT_LT(el, 0.0) << name << ": only rings looking down hit the ground";
      EXPECT_NEAR(pc.xyz[i].norm(), h / std::sin(-el), 1e-3) << name;
      EXPECT_NEAR(pc.xyz[i].z() + h, 0.0, 1e-3) << name;
      EXPECT_EQ(pc.label[i], id(SemanticClass::Ground));
      ++per_ring[pc.ring[i]];
    }
    // Every column returns for each ring whose ground range is inside max_range.
    for (std::size_t r = 0; r < m.elevation_deg.size(); ++r) {
      const double el = m.elevation_deg[r] * kDeg;
      if (el < 0 && h / std::sin(-el) < m.max_range - 1.0) {
        EXPECT_EQ(per_ring[r], m.columns) << name << " ring " << r;
      }
    }
  }
}

TEST(Lidar, WeakEchoesAreLostByTheRadarEquation) {
  // Ground (rho 0.25) seen from h at elevation el: incidence cos = sin(-el), so the echo is
  // detected only while h / sin(-el) <= max_range * sqrt(0.25 sin(-el) / 0.8).
  const World w = flat_world();
  const Scene scene(w);
  const double h = 2.0;
  LidarModel m = ideal("os1-64");
  m.range_by_reflectivity = true;
  const PointCloud pc = simulate_scan(scene, m, [&](double) { return at(0, 0, h); }, 0.0, 1);
  std::vector<int> per_ring(m.elevation_deg.size(), 0);
  for (std::size_t i = 0; i < pc.size(); ++i) ++per_ring[pc.ring[i]];
  int seen = 0, lost = 0;
  for (std::size_t r = 0; r < m.elevation_deg.size(); ++r) {
    const double s = std::sin(-m.elevation_deg[r] * kDeg);
    if (s <= 0) continue;
    const double range = h / s, limit = m.max_range * std::sqrt(0.25 * s / 0.8);
    if (range < 0.98 * limit) {
      EXPECT_EQ(per_ring[r], m.columns) << "ring " << r;
      ++seen;
    }
    if (range > 1.02 * limit) {
      EXPECT_EQ(per_ring[r], 0) << "ring " << r;
      ++lost;
    }
  }
  EXPECT_GT(seen, 5);
  EXPECT_GT(lost, 5);
}

TEST(Lidar, CylinderAtKnownDistance) {
  World w;
  const double d = 6.0, radius = 0.3;
  w.cones.push_back(stem(d, 0, radius));
  const Scene scene(w);
  const LidarModel m = ideal("xt32");  // has a 0 deg ring (ring 16)
  ASSERT_DOUBLE_EQ(m.elevation_deg[16], 0.0);
  const PointCloud pc = simulate_scan(scene, m, [](double) { return at(0, 0, 1); }, 0.0, 1);
  double best_az = 1e9, best_range = 0;
  int n = 0;
  for (std::size_t i = 0; i < pc.size(); ++i) {
    EXPECT_EQ(pc.label[i], id(SemanticClass::Stem));
    if (pc.ring[i] != 16) continue;
    ++n;
    const double az = std::abs(std::atan2(pc.xyz[i].y(), pc.xyz[i].x()));
    EXPECT_LT(az, std::asin(radius / d) + 1e-3);
    if (az < best_az) best_az = az, best_range = pc.xyz[i].norm();
  }
  // The stem subtends 2 asin(0.3 / 6) = 5.7 deg = ~32 columns of 0.18 deg.
  EXPECT_NEAR(n, 2 * std::asin(radius / d) / (0.18 * kDeg), 2);
  EXPECT_LT(best_az, 1e-9);
  EXPECT_NEAR(best_range, d - radius, 0.01);
}

TEST(Lidar, MotionSkewIsExact) {
  World w = flat_world();
  const Eigen::Vector2d axis(5.0, 2.0);
  const double radius = 0.4;
  w.cones.push_back(stem(axis.x(), axis.y(), radius));
  const Scene scene(w);
  const double yaw_rate = 2.0, speed = 3.0, h = 1.5, t0 = 12.3;
  // Fast turn and drive with a little roll: 11 deg and 0.3 m within the sweep.
  auto pose = [&](double t) {
    const double s = t - t0;
    return SE3(SO3::exp(Eigen::Vector3d(0.1 * std::sin(7 * s), 0, yaw_rate * s)),
               Eigen::Vector3d(speed * s, 0.5 * s, h + 0.2 * s));
  };
  for (const auto& name : {"os1-64", "vlp16", "mid360"}) {
    const LidarModel m = ideal(name);
    const PointCloud moving = simulate_scan(scene, m, pose, t0, 7);
    const PointCloud still = simulate_scan(scene, m, [&](double) { return pose(t0); }, t0, 7);
    EXPECT_EQ(moving.stamp, t0);
    ASSERT_GT(moving.size(), 1000u);
    int on_stem = 0;
    for (std::size_t i = 0; i < moving.size(); ++i) {
      const double t = moving.time[i];
      ASSERT_GE(t, 0.0);
      ASSERT_LT(t, 1.0 / m.rate_hz);
      const Eigen::Vector3d p = pose(t0 + t) * moving.xyz[i];
      if (moving.label[i] == id(SemanticClass::Ground)) {
        EXPECT_NEAR(p.z(), 0.0, 1e-3) << name;
      } else {
        ASSERT_EQ(moving.label[i], id(SemanticClass::Stem));
        EXPECT_NEAR((p.head<2>() - axis).norm(), radius, 1e-3) << name;
        ++on_stem;
      }
      if (!m.non_repetitive) {  // column time
        const double k = column_of(moving.xyz[i], m.columns);
        ASSERT_NEAR(k, std::round(k), 1e-6);
        const long c = std::lround(k) % m.columns;
        EXPECT_EQ(moving.time[i], float(c / (m.columns * m.rate_hz))) << name;
      }
    }
    EXPECT_GT(on_stem, 20) << name;
    // The motion really changed the scan.
    double moved = 0;
    for (std::size_t i = 0; i < std::min(moving.size(), still.size()); ++i)
      moved = std::max(moved, (moving.xyz[i] - still.xyz[i]).norm());
    EXPECT_GT(moved, 0.1) << name;
  }
}

TEST(Lidar, RingAndColumnStructure) {
  const World w = stand_world();
  const Scene scene(w);
  const LidarModel m = lidar_model("os1-64");  // with noise and mixed pixels: both act along the ray
  const PointCloud pc = simulate_scan(scene, m, [](double) { return at(0.2, -0.1, 1.2); }, 0.0, 3);
  ASSERT_GT(pc.size(), 20000u);
  std::set<int> rings;
  float last_time = 0;
  for (std::size_t i = 0; i < pc.size(); ++i) {
    ASSERT_LT(pc.ring[i], 64);
    rings.insert(pc.ring[i]);
    const Eigen::Vector3d& p = pc.xyz[i];
    const double el = std::atan2(p.z(), std::hypot(p.x(), p.y())) / kDeg;
    EXPECT_NEAR(el, m.elevation_deg[pc.ring[i]], 0.05);
    const double k = column_of(p, m.columns);
    EXPECT_NEAR(k, std::round(k), 1e-3);
    EXPECT_GE(pc.time[i], last_time);  // merged in column order
    last_time = pc.time[i];
    EXPECT_GE(p.norm(), m.min_range);
    EXPECT_LE(p.norm(), m.max_range);
    EXPECT_GE(pc.intensity[i], 0.f);
    EXPECT_LE(pc.intensity[i], 255.f);
  }
  EXPECT_EQ(rings.size(), 64u);  // lower rings see the ground, upper ones the stems
}

TEST(Lidar, MixedPixelsAtEdges) {
  const World w = stand_world();
  const Scene scene(w);
  LidarModel m = ideal("os1-64");
  m.beam_divergence_rad = 0.05;  // exaggerated so many beams straddle a stem edge
  const PointCloud pc = simulate_scan(scene, m, [](double) { return at(0, 0, 1.2); }, 0.0, 3);
  // Mixed points float between stem and background: neither on a stem nor on the ground.
  int floating = 0;
  for (std::size_t i = 0; i < pc.size(); ++i) {
    const Eigen::Vector3d p = pc.xyz[i] + Eigen::Vector3d(0, 0, 1.2);
    bool on_stem = false;
    for (const Cone& c : w.cones)
      on_stem |= std::abs((p.head<2>() - c.p0.head<2>().cast<double>()).norm() - c.r0) < 1e-3;
    if (!on_stem && std::abs(p.z()) > 1e-3) ++floating;
  }
  EXPECT_GT(floating, 50);
}

TEST(Lidar, Deterministic) {
  const World w = stand_world();
  const Scene scene(w);
  const LidarModel m = lidar_model("os1-64");
  auto pose = [](double t) { return at(1.0 * t, 0, 1.2, 0.5 * t); };
  const PointCloud a = simulate_scan(scene, m, pose, 0.0, 42);
  const PointCloud b = simulate_scan(scene, m, pose, 0.0, 42);
  expect_identical(a, b);
  const PointCloud c = simulate_scan(scene, m, pose, 0.0, 43);
  bool differs = a.size() != c.size();
  for (std::size_t i = 0; !differs && i < a.size(); ++i) differs = a.xyz[i] != c.xyz[i];
  EXPECT_TRUE(differs);
  PointCloud one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = simulate_scan(scene, m, pose, 0.0, 42);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = simulate_scan(scene, m, pose, 0.0, 42);
  }
  expect_identical(a, one);
  expect_identical(a, two);
  // Dropout happens at about the configured rate: an ideal scan has ~1 % more points.
  LidarModel no_dropout = m;
  no_dropout.dropout = 0.0;
  const PointCloud full = simulate_scan(scene, no_dropout, pose, 0.0, 42);
  EXPECT_NEAR(double(a.size()) / full.size(), 1.0 - m.dropout, 0.01);
}

TEST(Lidar, Mid360FrameCoversFov) {
  // Closed box around the sensor, so every direction returns.
  World w;
  Mesh box;
  const float s = 15.f;
  for (int i = 0; i < 8; ++i) box.vertices.emplace_back(i & 1 ? s : -s, i & 2 ? s : -s, i & 4 ? s : -s);
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    box.triangles.emplace_back(f[0], f[1], f[2]);
    box.triangles.emplace_back(f[0], f[2], f[3]);
  }
  box.label = id(SemanticClass::Rock);
  w.meshes.push_back(box);
  const Scene scene(w);
  LidarModel m = lidar_model("mid360");
  m.range_by_reflectivity = false;  // coverage of the pattern only: every direction returns
  auto pose = [](double) { return SE3(); };
  const PointCloud a = simulate_scan(scene, m, pose, 0.0, 5);
  const PointCloud b = simulate_scan(scene, m, pose, 0.1, 5);
  EXPECT_GT(a.size(), 19500u);
  EXPECT_LE(a.size(), 20000u);
  // 12 x 6 bins of 30 deg azimuth x ~10 deg elevation are all hit in one frame.
  std::vector<int> bins(72, 0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector3d& p = a.xyz[i];
    const double el = std::atan2(p.z(), std::hypot(p.x(), p.y())) / kDeg;
    ASSERT_GE(el, -7.0 - 1e-6);
    ASSERT_LE(el, 52.0 + 1e-6);
    ASSERT_LT(a.ring[i], 4);
    EXPECT_NEAR(el, m.elevation_deg[a.ring[i]], 14.75 / 2 + 1e-6);  // the line's own band
    ASSERT_LT(a.time[i], 0.1f);
    const double az = std::atan2(p.y(), p.x()) / kDeg + 180.0;
    const int ia = std::min(11, int(az / 30.0)), ie = std::min(5, int((el + 7.0) / (59.0 / 6)));
    ++bins[ia * 6 + ie];
  }
  for (int n : bins) EXPECT_GT(n, 50);
  // The next frame is a different pattern: few directions repeat.
  int same = 0;
  for (std::size_t i = 0, j = 0; i < a.size() && j < b.size(); ++i, ++j)
    same += (a.xyz[i].normalized() - b.xyz[j].normalized()).norm() < 1e-4;
  EXPECT_LT(same, int(a.size() / 20));
}

TEST(Camera, GroundBelowSkyAbove) {
  const World w = flat_world();
  const Scene scene(w);
  const CameraModel cam;  // 640 x 400, f = 400
  const double h = 2.0;
  // Optical frame (z forward, x right, y down) looking along world +x, pitched down by p.
  auto camera = [&](double p) {
    Eigen::Matrix3d R;
    R.col(2) = Eigen::Vector3d(std::cos(p), 0, -std::sin(p));  // forward
    R.col(0) = Eigen::Vector3d(0, -1, 0);                      // right
    R.col(1) = R.col(2).cross(R.col(0));                       // down
    return SE3(SO3::from_matrix(R), Eigen::Vector3d(0, 0, h));
  };
  const CameraImage img = render_camera(scene, cam, camera(0.0));
  ASSERT_EQ(img.width, 640);
  ASSERT_EQ(img.height, 400);
  ASSERT_EQ(img.rgb.size(), 640u * 400 * 3);
  ASSERT_EQ(img.label.size(), 640u * 400);
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const int l = img.label[v * img.width + u];
      if (v <= 200) {
        ASSERT_EQ(l, id(SemanticClass::Sky)) << u << "," << v;
      }
      // Rows from ~13 px below the horizon reach the ground within max_range 80 m.
      if (v >= 220) {
        ASSERT_EQ(l, id(SemanticClass::Ground)) << u << "," << v;
      }
    }
  std::set<std::uint32_t> colours;
  for (std::size_t i = 0; i < img.label.size(); ++i)
    colours.insert(img.rgb[3 * i] << 16 | img.rgb[3 * i + 1] << 8 | img.rgb[3 * i + 2]);
  EXPECT_GT(colours.size(), 100u);
  // Ground is brown-ish (red > blue), sky blue-ish.
  const std::size_t g = 399 * 640 + 320, s = 0;
  EXPECT_GT(img.rgb[3 * g], img.rgb[3 * g + 2]);
  EXPECT_GT(img.rgb[3 * s + 2], img.rgb[3 * s]);

  const CameraImage down = render_camera(scene, cam, camera(45 * kDeg));
  EXPECT_EQ(down.label[200 * 640 + 320], id(SemanticClass::Ground));
  const CameraImage again = render_camera(scene, cam, camera(45 * kDeg));
  EXPECT_EQ(down.rgb, again.rgb);
}

// Issue 20: the robot's body. A chassis box under the sensor (base frame x in [-1, 1], y in
// [-0.8, 0.8], z in [-0.4, -0.2], sensor at the base origin 1 m above flat ground): each downward beam that meets the box top returns
// from z = -0.2 with label 0 at range 0.2 / sin(-elevation); the others still reach the ground.
TEST(Lidar, SelfReturnsFromTheBodyBox) {
  const World w = flat_world();
  const Scene scene(w);
  const LidarModel m = ideal("os1-64");
  SelfBody body;
  body.boxes.push_back({Eigen::Vector3d(-1.0, -0.8, -0.4), Eigen::Vector3d(1.0, 0.8, -0.2)});
  const PointCloud pc = simulate_scan(scene, m, [](double) { return at(0, 0, 1.0); }, 0.0, 1, &body);
  std::size_t self = 0, ground = 0;
  for (std::size_t i = 0; i < pc.size(); ++i) {
    const Eigen::Vector3d& p = pc.xyz[i];
    const double el = m.elevation_deg[pc.ring[i]] * kDeg;
    // Where the ray crosses z = -0.2: inside the box's footprint or not.
    const Eigen::Vector2d q = p.head<2>().normalized() * (0.2 / std::tan(-el));
    const auto inside = [&](double m) { return el < 0 && std::abs(q.x()) <= 1.0 + m && std::abs(q.y()) <= 0.8 + m; };
    if (pc.label[i] == 0) {
      ++self;
      EXPECT_NEAR(p.z(), -0.2, 1e-6);
      EXPECT_NEAR(p.norm(), 0.2 / std::sin(-el), 1e-6);
      EXPECT_TRUE(inside(1e-6)) << i;
    } else {
      ++ground;
      EXPECT_NEAR(p.z(), -1.0, 1e-3);
      EXPECT_FALSE(inside(-1e-6) && 0.2 / std::sin(-el) >= m.min_range) << i;
    }
  }
  EXPECT_GT(self, 1000u);
  EXPECT_GT(ground, 10000u);
  // Without the body the same scan is all ground.
  const PointCloud bare = simulate_scan(scene, m, [](double) { return at(0, 0, 1.0); }, 0.0, 1);
  for (auto l : bare.label) ASSERT_EQ(l, id(SemanticClass::Ground));
}
