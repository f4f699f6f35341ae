#include "augment.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sylva::learning {
namespace {

float uniform(std::mt19937& rng, float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(rng); }
bool chance(std::mt19937& rng, double p) { return p > 0 && uniform(rng, 0.f, 1.f) < p; }

// Keeps point i where keep(i); labels and rings follow.
template <class Keep>
void filter(TrainScan& s, const Keep& keep) {
  std::size_t out = 0;
  const bool rings = s.rings.size() == s.points.size();
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    if (!keep(i)) continue;
    s.points[out] = s.points[i], s.labels[out] = s.labels[i];
    if (rings) s.rings[out] = s.rings[i];
    ++out;
  }
  s.points.resize(out), s.labels.resize(out);
  if (rings) s.rings.resize(out);
}

// Which rings survive: every 2nd / 4th (a sparser sensor of the same field of view), then a
// random share of the rest dropped (dead or masked beams).
std::vector<std::uint8_t> ring_mask(const TrainScan& s, const SensorAugment& cfg, std::mt19937& rng) {
  int rings = 0;
  for (auto r : s.rings) rings = std::max(rings, int(r) + 1);
  std::vector<std::uint8_t> keep(std::size_t(rings), 1);
  if (rings >= 16 && chance(rng, cfg.ring_thinning)) {
    const int step = rings >= 64 && chance(rng, 0.5) ? 4 : 2, phase = int(rng() % unsigned(step));
    for (int r = 0; r < rings; ++r) keep[std::size_t(r)] = (r % step) == phase;
  }
  if (rings >= 8 && chance(rng, cfg.beam_dropout)) {
    const float share = uniform(rng, 0.f, 0.3f);
    for (auto& k : keep) k = k && !chance(rng, share);
  }
  return keep;
}

}  // namespace

void sensor_augment(TrainScan& s, const SensorAugment& cfg, std::mt19937& rng) {
  if (s.rings.size() == s.points.size() && !s.points.empty()) {
    const std::vector<std::uint8_t> keep = ring_mask(s, cfg, rng);
    filter(s, [&](std::size_t i) { return keep[s.rings[i]] != 0; });
  }
  if (chance(rng, cfg.sector_dropout)) {  // no-return sectors (wet or black surfaces, a blocked view)
    const int n = 1 + int(rng() % 3u);
    std::vector<std::pair<float, float>> sectors;
    for (int k = 0; k < n; ++k) {
      const float c = uniform(rng, -std::numbers::pi_v<float>, std::numbers::pi_v<float>);
      sectors.emplace_back(c, uniform(rng, 5.f, 30.f) * std::numbers::pi_v<float> / 180.f);
    }
    filter(s, [&](std::size_t i) {
      const float az = std::atan2(s.points[i].y(), s.points[i].x());
      for (const auto& [c, h] : sectors)
        if (std::abs(std::remainder(az - c, 2 * std::numbers::pi_v<float>)) < h) return false;
      return true;
    });
  }
  if (chance(rng, cfg.far_dropout)) {  // weak far echoes lost: p = a (r / 60 m)^2
    const float a = uniform(rng, 0.f, 0.8f);
    filter(s, [&](std::size_t i) { return !chance(rng, std::min(1.f, a * s.points[i].squaredNorm() / 3600.f)); });
  }
  if (chance(rng, cfg.density)) {
    const float keep = uniform(rng, 0.4f, 1.f);
    filter(s, [&](std::size_t i) { return chance(rng, keep); });
  }
  if (chance(rng, cfg.range_noise)) {  // extra range noise along the ray
    std::normal_distribution<float> n(0.f, uniform(rng, 0.f, 0.03f));
    for (auto& p : s.points)
      if (const float r = p.norm(); r > 1e-3f) p *= (r + n(rng)) / r;
  }
}

NetPoints augmented_net_points(const TrainScan& s, const NetConfig& net, const TrainConfig& cfg, bool tilt,
                               std::mt19937& rng, std::vector<std::uint16_t>& labels) {
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  Eigen::Vector3f t = Eigen::Vector3f::Zero();
  if (net.input != "sensor") {
    R = s.T_base_lidar.rotation().cast<float>(), t = s.T_base_lidar.translation().cast<float>();
    if (tilt && cfg.sensor.tilt_deg > 0) {  // the extrinsic is known only to a few degrees
      const float a = float(cfg.sensor.tilt_deg * std::numbers::pi / 180.0);
      R = R * (Eigen::AngleAxisf(uniform(rng, -a, a), Eigen::Vector3f::UnitX()) *
               Eigen::AngleAxisf(uniform(rng, -a, a), Eigen::Vector3f::UnitY())).toRotationMatrix();
    }
  }
  const float yaw = float(cfg.max_rotation) * uniform(rng, -1.f, 1.f);
  const float sc = 1.f + float(cfg.scale_jitter) * uniform(rng, -1.f, 1.f);
  const float fx = cfg.flips && chance(rng, 0.5) ? -1.f : 1.f, fy = cfg.flips && chance(rng, 0.5) ? -1.f : 1.f;
  Eigen::Matrix3f A = sc * Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix() *
                      Eigen::Vector3f(fx, fy, 1.f).asDiagonal();
  NetPoints out;
  out.sensor = A * t;
  const Eigen::Matrix3f M = A * R;
  const Eigen::Vector3f b = A * t;
  out.xyz.reserve(s.points.size());
  labels.clear();
  labels.reserve(s.points.size());
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    if (cfg.dropout > 0 && chance(rng, cfg.dropout)) continue;
    out.xyz.push_back(M * s.points[i] + b);
    labels.push_back(s.labels[i]);
  }
  return out;
}

}  // namespace sylva::learning
