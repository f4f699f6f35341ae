#include "sylva/grid/layers.hpp"

#include "sylva/core/log_odds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>

namespace sylva::grid {

void circular_mean_filter(GridMap& map, int src, int dst, double radius, int fallback) {
  const int n = map.size();
  const int r = int(std::floor(radius / map.resolution() + 1e-9));
  // Unwrapped window and per-row prefix sums of values and valid counts.
  const std::vector<float> v = map.unwrapped(src);
  const std::size_t w = std::size_t(n) + 1;
  std::vector<double> sum(std::size_t(n) * w, 0.0);
  std::vector<int> cnt(std::size_t(n) * w, 0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float x = v[std::size_t(j) * n + i];
      const bool ok = !std::isnan(x);
      sum[j * w + i + 1] = sum[j * w + i] + (ok ? x : 0.0);
      cnt[j * w + i + 1] = cnt[j * w + i] + (ok ? 1 : 0);
    }
  std::vector<int> half(std::size_t(2 * r + 1));
  for (int dy = -r; dy <= r; ++dy) half[std::size_t(dy + r)] = int(std::floor(std::sqrt(double(r * r - dy * dy)) + 1e-9));
  std::vector<float>& out = map.data(dst);
  const float* fb = fallback >= 0 ? map.data(fallback).data() : nullptr;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::size_t s_out = map.slot(i, j);
      const float own_fallback = fb ? fb[s_out] : std::numeric_limits<float>::quiet_NaN();
      if (std::isnan(v[std::size_t(j) * n + i]) && std::isnan(own_fallback)) {
        out[s_out] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      double s = 0;
      int c = 0;
      for (int dy = std::max(-r, -j); dy <= std::min(r, n - 1 - j); ++dy) {
        const int h = half[std::size_t(dy + r)];
        const int a = std::max(i - h, 0), b = std::min(i + h, n - 1) + 1;
        const std::size_t row = std::size_t(j + dy) * w;
        s += sum[row + b] - sum[row + a];
        c += cnt[row + b] - cnt[row + a];
      }
      out[s_out] = c > 0 ? float(s / c) : own_fallback;
    }
}

void circular_min_filter(GridMap& map, int src, int dst, double radius) {
  const int n = map.size();
  const int r = int(std::floor(radius / map.resolution() + 1e-9));
  const std::vector<float> v = map.unwrapped(src);
  // Row-wise sliding minima for each half width (one pass per distinct width), then the disc
  // as the minimum over its rows.
  std::vector<int> half(std::size_t(2 * r + 1));
  for (int dy = -r; dy <= r; ++dy) half[std::size_t(dy + r)] = int(std::floor(std::sqrt(double(r * r - dy * dy)) + 1e-9));
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<std::vector<float>> rowmin(std::size_t(r + 1));
  for (int h = 0; h <= r; ++h) {
    if (std::find(half.begin(), half.end(), h) == half.end()) continue;
    std::vector<float>& m = rowmin[std::size_t(h)];
    m.assign(std::size_t(n) * n, inf);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        float best = inf;
        for (int x = std::max(i - h, 0); x <= std::min(i + h, n - 1); ++x) {
          const float z = v[std::size_t(j) * n + x];
          if (z < best) best = z;  // NaN compares false
        }
        m[std::size_t(j) * n + i] = best;
      }
  }
  std::vector<float>& out = map.data(dst);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      float best = inf;
      for (int dy = std::max(-r, -j); dy <= std::min(r, n - 1 - j); ++dy)
        best = std::min(best, rowmin[std::size_t(half[std::size_t(dy + r)])][std::size_t(j + dy) * n + i]);
      out[map.slot(i, j)] = best == inf ? std::numeric_limits<float>::quiet_NaN() : best;
    }
}

void reject_above(GridMap& map, int src, int floor, int dst, double max_step) {
  const std::vector<float>& a = map.data(src);
  const std::vector<float>& f = map.data(floor);
  std::vector<float>& out = map.data(dst);
  for (std::size_t s = 0; s < a.size(); ++s)
    out[s] = a[s] <= f[s] + float(max_step) ? a[s] : std::numeric_limits<float>::quiet_NaN();
}

void accumulate_class_log_odds(float* const* L, std::size_t slot, const float* n, int k, double eps, double limit) {
  double total = 0;
  for (int c = 0; c < k; ++c) total += n[c];
  if (total <= 0) return;
  for (int c = 0; c < k; ++c) {
    const double p = std::clamp(double(n[c]) / total, eps, 1.0 - eps);
    L[c][slot] = float(std::clamp(double(L[c][slot]) + log_odds(p), -limit, limit));
  }
}

int argmax_class(const float* const* L, std::size_t slot, int k) {
  int best = 0;
  for (int c = 1; c < k; ++c)
    if (L[c][slot] > L[best][slot]) best = c;
  return best;
}

void fuse_height(float& h, float& var, float& scan_of_h, float z, float var_z, float scan, const ElevationMapConfig& c) {
  if (std::isnan(h)) {
    h = z, var = var_z, scan_of_h = scan;
    return;
  }
  const double mahalanobis = std::abs(double(z) - h) / std::sqrt(double(var));
  if (mahalanobis > c.mahalanobis_threshold) {
    if (scan_of_h == scan) {
      if (z > h) h = z, var = var_z;  // same scan: the higher measurement wins
    } else {
      var = float(std::min(double(var) + c.multi_height_noise, c.max_variance));  // later scans may replace it
      if (var >= c.max_variance) h = z, var = var_z, scan_of_h = scan;
    }
    return;
  }
  h = (var * z + var_z * h) / (var + var_z);
  var = float(std::max(double(var) * var_z / (var + var_z), c.min_variance));
  scan_of_h = scan;
}

void slope_filter(GridMap& map, int src, int dst) {
  const int n = map.size();
  const double res = map.resolution();
  const std::vector<float> v = map.unwrapped(src);
  std::vector<float>& out = map.data(dst);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      float slope = std::numeric_limits<float>::quiet_NaN();
      const float zc = v[std::size_t(j) * n + i];
      if (!std::isnan(zc)) {
        // z - zc = a x + b y + c over the neighbours (x, y in cells), normal equations.
        double sxx = 0, sxy = 0, syy = 0, sx = 0, sy = 0, sxz = 0, syz = 0, sz = 0;
        int cnt = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = i + dx, y = j + dy;
            if (x < 0 || y < 0 || x >= n || y >= n) continue;
            const float z = v[std::size_t(y) * n + x];
            if (std::isnan(z)) continue;
            const double dz = z - zc;
            sxx += dx * dx, sxy += dx * dy, syy += dy * dy, sx += dx, sy += dy;
            sxz += dx * dz, syz += dy * dz, sz += dz, ++cnt;
          }
        if (cnt >= 5) {
          Eigen::Matrix3d A;
          A << sxx, sxy, sx, sxy, syy, sy, sx, sy, double(cnt);
          const Eigen::Vector3d abc = A.ldlt().solve(Eigen::Vector3d(sxz, syz, sz));
          slope = float(std::atan(std::hypot(abc.x(), abc.y()) / res));
        }
      }
      out[map.slot(i, j)] = slope;
    }
}

}  // namespace sylva::grid
