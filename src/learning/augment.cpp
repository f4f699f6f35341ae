#include "augment.hpp"

#include <cmath>

namespace sylva::learning {

void augment(std::vector<Eigen::Vector3f>& points, std::vector<std::uint16_t>& labels, const TrainConfig& cfg,
             std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.f, 1.f), u01(0.f, 1.f);
  const float yaw = float(cfg.max_rotation) * u(rng), s = 1.f + float(cfg.scale_jitter) * u(rng);
  const float fx = cfg.flips && u01(rng) < 0.5f ? -1.f : 1.f, fy = cfg.flips && u01(rng) < 0.5f ? -1.f : 1.f;
  const float c = std::cos(yaw), sn = std::sin(yaw);
  std::size_t out = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (cfg.dropout > 0 && u01(rng) < cfg.dropout) continue;
    const Eigen::Vector3f p = points[i];
    const float x = fx * p.x(), y = fy * p.y();
    points[out] = Eigen::Vector3f(s * (c * x - sn * y), s * (sn * x + c * y), s * p.z());
    labels[out] = labels[i];
    ++out;
  }
  points.resize(out);
  labels.resize(out);
}

}  // namespace sylva::learning
