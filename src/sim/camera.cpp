#include "sylva/sim/camera.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "sylva/core/classes.hpp"
#include "sylva/core/error.hpp"

// Pixel (u, v) has its centre at (u, v) in the intrinsics (OpenCV convention), so
// the pixel at (cx, cy) looks exactly along the optical axis. Colours are
// linear 0..1 until the final 8-bit rounding.

namespace sylva::sim {
namespace {

using Rgb = Eigen::Vector3d;

const Eigen::Vector3d kSun = Eigen::Vector3d(0.4, 0.3, 0.85).normalized();  // high morning sun
constexpr double kAmbient = 0.45, kDiffuse = 0.65;
constexpr double kFogDistance = 250.0;  // m; e^-1 of the colour left at this distance
const Rgb kHorizon(0.78, 0.86, 0.95), kZenith(0.42, 0.62, 0.90);

Rgb sky(const Eigen::Vector3d& d) {
  const double s = std::clamp(d.z(), 0.0, 1.0);
  return kHorizon + (kZenith - kHorizon) * std::sqrt(s);
}

// Integer lattice hash -> [0, 1).
double lattice(std::int64_t x, std::int64_t y, std::int64_t z, std::uint64_t salt) {
  std::uint64_t h = salt * 0x9E3779B97F4A7C15ull;
  h ^= std::uint64_t(x) * 0xBF58476D1CE4E5B9ull;
  h = (h ^ (h >> 29)) * 0x94D049BB133111EBull;
  h ^= std::uint64_t(y) * 0xD6E8FEB86659FD93ull;
  h = (h ^ (h >> 32)) * 0xBF58476D1CE4E5B9ull;
  h ^= std::uint64_t(z) * 0x9E3779B97F4A7C15ull;
  h = (h ^ (h >> 31)) * 0x94D049BB133111EBull;
  return double((h ^ (h >> 29)) >> 11) * 0x1.0p-53;
}

// Smooth value noise in [0, 1) of a world position (already scaled to lattice units),
// so texture sticks to surfaces as the camera moves.
double value_noise(const Eigen::Vector3d& p, std::uint64_t salt) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const auto ix = std::int64_t(fx), iy = std::int64_t(fy), iz = std::int64_t(fz);
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  const double tx = smooth(p.x() - fx), ty = smooth(p.y() - fy), tz = smooth(p.z() - fz);
  double acc = 0.0;
  for (int k = 0; k < 8; ++k) {
    const int dx = k & 1, dy = (k >> 1) & 1, dz = (k >> 2) & 1;
    const double w = (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty) * (dz ? tz : 1 - tz);
    acc += w * lattice(ix + dx, iy + dy, iz + dz, salt);
  }
  return acc;
}

struct Look {  // per-class appearance
  Rgb base, alt;          // colour and the variant texture mixes toward
  Eigen::Vector3d scale;  // lattice cells per metre along x, y, z (anisotropic for bark)
  double contrast;        // brightness variation
};

const Look& look(std::uint16_t label) {
  static const Look kLooks[kNumClasses] = {
      {{0.5, 0.5, 0.5}, {0.4, 0.4, 0.4}, {2, 2, 2}, 0.2},                   // unknown
      {{0.40, 0.30, 0.20}, {0.24, 0.17, 0.11}, {1.5, 1.5, 1.5}, 0.35},      // ground: soil and litter
      {{0.55, 0.62, 0.24}, {0.72, 0.70, 0.30}, {8, 8, 8}, 0.30},            // grass: green-yellow
      {{0.18, 0.34, 0.13}, {0.12, 0.25, 0.09}, {5, 5, 5}, 0.35},            // shrub: darker green
      {{0.40, 0.35, 0.30}, {0.30, 0.26, 0.22}, {14, 14, 2}, 0.30},          // stem: furrowed bark
      {{0.24, 0.48, 0.18}, {0.35, 0.52, 0.15}, {4, 4, 4}, 0.40},            // canopy
      {{0.52, 0.52, 0.50}, {0.38, 0.40, 0.36}, {3, 3, 3}, 0.30},            // rock, lichen-ish
      {{0.30, 0.22, 0.15}, {0.20, 0.15, 0.10}, {6, 6, 6}, 0.35},            // deadwood
      {{0.70, 0.12, 0.10}, {0.12, 0.20, 0.50}, {3, 3, 3}, 0.15},            // dynamic: red top / blue legs
      {{0.78, 0.86, 0.95}, {0.78, 0.86, 0.95}, {1, 1, 1}, 0.0},             // sky (not hit)
  };
  return kLooks[label < kNumClasses ? label : 0];
}

Rgb surface_colour(const World& world, std::uint16_t label, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  const Look& lk = look(label);
  const Eigen::Vector3d q = p.cwiseProduct(lk.scale);
  const double coarse = value_noise(q, label), fine = value_noise(4.0 * q, label + 97u);
  Rgb c;
  if (label == id(SemanticClass::Dynamic)) {
    // Clothing: shirt above the hips, trousers below (height over the terrain).
    const Heightfield& hf = world.terrain;
    const double ground = (hf.nx >= 2 && hf.ny >= 2) ? hf.height(p.x(), p.y()) : 0.0;
    c = (p.z() - ground > 0.9) ? lk.base : lk.alt;
  } else {
    c = lk.base + (lk.alt - lk.base) * coarse;
  }
  c *= 1.0 + lk.contrast * (0.65 * (coarse - 0.5) + 0.35 * (fine - 0.5)) * 2.0;
  // Normals face the camera; thin leaves also pass some light seen from the shady side.
  const double cos_sun = n.dot(kSun);
  const bool thin = label == id(SemanticClass::Canopy) || label == id(SemanticClass::Shrub) ||
                    label == id(SemanticClass::Grass);
  const double lambert = cos_sun > 0 ? cos_sun : (thin ? -0.3 * cos_sun : 0.0);
  return c * (kAmbient + kDiffuse * lambert);
}

std::uint8_t to_byte(double v) { return std::uint8_t(std::lround(255.0 * std::clamp(v, 0.0, 1.0))); }

}  // namespace

CameraImage render_camera(const Scene& scene, const CameraModel& model, const SE3& T_world_camera) {
  if (model.width <= 0 || model.height <= 0 || model.fx <= 0 || model.fy <= 0 || model.max_range <= 0)
    throw Error("camera needs positive width, height, fx, fy and max_range");
  CameraImage img;
  img.width = model.width, img.height = model.height;
  img.rgb.assign(std::size_t(model.width) * model.height * 3, 0);
  img.label.assign(std::size_t(model.width) * model.height, id(SemanticClass::Sky));
  const Eigen::Matrix3d R = T_world_camera.rotation();
  const Eigen::Vector3d o = T_world_camera.translation();

  // Pixels are independent and noise-free: rows in parallel are deterministic.
  tbb::parallel_for(tbb::blocked_range<int>(0, model.height), [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v != rows.end(); ++v)
      for (int u = 0; u < model.width; ++u) {
        const Eigen::Vector3d dc((u - model.cx) / model.fx, (v - model.cy) / model.fy, 1.0);
        const Eigen::Vector3d d = (R * dc).normalized();
        const Hit h = scene.intersect(o, d, model.max_range);
        const std::size_t i = std::size_t(v) * model.width + u;
        Rgb c;
        if (!h.hit) {
          c = sky(d);
        } else {
          img.label[i] = std::uint8_t(h.label);
          const Eigen::Vector3d p = o + h.range * d;
          const double fog = 1.0 - std::exp(-h.range / kFogDistance);
          c = surface_colour(scene.world(), h.label, p, h.normal) * (1.0 - fog) + kHorizon * fog;
        }
        for (int k = 0; k < 3; ++k) img.rgb[3 * i + k] = to_byte(c[k]);
      }
  });
  return img;
}

}  // namespace sylva::sim
