#include "ground.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sylva::learning {

void GroundEstimate::build(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint8_t>& use,
                           const Eigen::Vector3f& sensor, const GroundConfig& cfg) {
  cell_ = cfg.cell, inv_ = 1.f / cfg.cell, slope_ = cfg.slope;
  n_ = std::max(2, int(std::ceil(2.f * cfg.half_extent / cfg.cell)));
  x0_ = sensor.x() - 0.5f * float(n_) * cell_, y0_ = sensor.y() - 0.5f * float(n_) * cell_;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  lo1_.assign(std::size_t(n_) * n_, kInf);
  lo2_.assign(std::size_t(n_) * n_, kInf);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!use[i]) continue;
    const Eigen::Vector3f& p = points[i];
    const int cx = std::clamp(int(std::floor((p.x() - x0_) * inv_)), 0, n_ - 1);
    const int cy = std::clamp(int(std::floor((p.y() - y0_) * inv_)), 0, n_ - 1);
    const std::size_t k = std::size_t(cy) * n_ + cx;
    if (p.z() < lo1_[k]) lo2_[k] = lo1_[k], lo1_[k] = p.z();
    else if (p.z() < lo2_[k]) lo2_[k] = p.z();
  }
  // The second-lowest return of a cell: one stray point below the ground (a multipath echo) does
  // not sink the envelope around it; a cell with a single return keeps it.
  g_.resize(lo1_.size());
  bool any = false;
  for (std::size_t k = 0; k < g_.size(); ++k) {
    g_[k] = std::isfinite(lo2_[k]) ? lo2_[k] : lo1_[k];
    any = any || std::isfinite(g_[k]);
  }
  if (!any) std::fill(g_.begin(), g_.end(), 0.f);
  else envelope();
}

// g(c) = min over cells c' of (v(c') + slope * |c - c'|): two chamfer passes (8 neighbours).
void GroundEstimate::envelope() {
  const float d1 = slope_ * cell_, d2 = d1 * 1.41421356f;
  const int n = n_;
  auto G = [&](int x, int y) -> float& { return g_[std::size_t(y) * n + x]; };
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      float v = G(x, y);
      if (x > 0) v = std::min(v, G(x - 1, y) + d1);
      if (y > 0) {
        v = std::min(v, G(x, y - 1) + d1);
        if (x > 0) v = std::min(v, G(x - 1, y - 1) + d2);
        if (x + 1 < n) v = std::min(v, G(x + 1, y - 1) + d2);
      }
      G(x, y) = v;
    }
  for (int y = n - 1; y >= 0; --y)
    for (int x = n - 1; x >= 0; --x) {
      float v = G(x, y);
      if (x + 1 < n) v = std::min(v, G(x + 1, y) + d1);
      if (y + 1 < n) {
        v = std::min(v, G(x, y + 1) + d1);
        if (x + 1 < n) v = std::min(v, G(x + 1, y + 1) + d2);
        if (x > 0) v = std::min(v, G(x - 1, y + 1) + d2);
      }
      G(x, y) = v;
    }
}

float GroundEstimate::at(float x, float y) const {
  const float fx = std::clamp((x - x0_) * inv_ - 0.5f, 0.f, float(n_ - 1));
  const float fy = std::clamp((y - y0_) * inv_ - 0.5f, 0.f, float(n_ - 1));
  const int ix = std::min(int(fx), n_ - 2), iy = std::min(int(fy), n_ - 2);
  const float tx = fx - float(ix), ty = fy - float(iy);
  const float* r0 = &g_[std::size_t(iy) * n_ + ix];
  const float* r1 = r0 + n_;
  return (1 - ty) * ((1 - tx) * r0[0] + tx * r0[1]) + ty * ((1 - tx) * r1[0] + tx * r1[1]);
}

}  // namespace sylva::learning
