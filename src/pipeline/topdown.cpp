#include "sylva/pipeline/topdown.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>

namespace sylva::pipeline {

std::array<std::uint8_t, 3> viridis(double t) {
  // Matplotlib's viridis at 0, 1/8, ..., 1 (sRGB), linearly interpolated.
  static const std::uint8_t lut[9][3] = {{68, 1, 84},    {71, 44, 122},  {59, 81, 139},  {44, 113, 142}, {33, 144, 141},
                                         {39, 173, 129}, {92, 200, 99},  {170, 220, 50}, {253, 231, 37}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 8.0;
  const int i = std::min(int(t), 7);
  const double f = t - i;
  std::array<std::uint8_t, 3> c{};
  for (int k = 0; k < 3; ++k) c[k] = std::uint8_t(std::lround(lut[i][k] + f * (lut[i + 1][k] - lut[i][k])));
  return c;
}

io::Image8 traversability_image(const std::vector<map::OccupiedVoxel>& occupied, int max_pixels) {
  int x0 = INT_MAX, y0 = INT_MAX, x1 = INT_MIN, y1 = INT_MIN;
  for (const auto& v : occupied) {
    x0 = std::min(x0, v.key.x()), x1 = std::max(x1, v.key.x());
    y0 = std::min(y0, v.key.y()), y1 = std::max(y1, v.key.y());
  }
  if (occupied.empty()) x0 = y0 = x1 = y1 = 0;
  max_pixels = std::max(max_pixels, 1);
  auto crop = [&](int& lo, int& hi) {
    if (hi - lo + 1 <= max_pixels) return;
    const int mid = lo + (hi - lo) / 2;
    lo = mid - max_pixels / 2, hi = lo + max_pixels - 1;
  };
  crop(x0, x1), crop(y0, y1);
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  std::vector<int> lowest(std::size_t(w) * h, INT_MAX);
  std::vector<float> p(std::size_t(w) * h, 0.f);
  for (const auto& v : occupied) {
    if (v.p_traversability == 0.5f) continue;  // no score fused (0.5 exactly: OccupiedVoxel's default)
    const int x = v.key.x() - x0, y = v.key.y() - y0;
    if (x < 0 || y < 0 || x >= w || y >= h) continue;
    const std::size_t k = std::size_t(y) * w + x;
    if (v.key.z() < lowest[k]) lowest[k] = v.key.z(), p[k] = v.p_traversability;
  }
  io::Image8 im{w, h, 3, std::vector<std::uint8_t>(std::size_t(w) * h * 3, 0)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t k = std::size_t(y) * w + x;
      if (lowest[k] == INT_MAX) continue;
      const auto c = viridis(p[k]);
      std::memcpy(&im.data[(std::size_t(h - 1 - y) * w + x) * 3], c.data(), 3);  // +y up
    }
  return im;
}

}  // namespace sylva::pipeline
