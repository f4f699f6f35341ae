#include "sylva/navigation/route.hpp"

#include <algorithm>
#include <cmath>

namespace sylva::navigation {

Route::Route(std::vector<Eigen::Vector2d> points) : p_(std::move(points)) {
  s_.assign(p_.size(), 0.0);
  for (std::size_t i = 1; i < p_.size(); ++i) s_[i] = s_[i - 1] + (p_[i] - p_[i - 1]).norm();
}

Eigen::Vector2d Route::point(double s) const {
  if (p_.empty()) return Eigen::Vector2d::Zero();
  if (s <= 0.0) return p_.front();
  if (s >= length()) return p_.back();
  const std::size_t k = std::size_t(std::upper_bound(s_.begin(), s_.end(), s) - s_.begin()) - 1;
  const double ds = s_[k + 1] - s_[k];
  return ds > 0.0 ? Eigen::Vector2d(p_[k] + (s - s_[k]) / ds * (p_[k + 1] - p_[k])) : p_[k];
}

double Route::progress(const Eigen::Vector2d& xy) const {
  double best_d = INFINITY, best_s = 0.0;
  for (std::size_t i = 0; i + 1 < p_.size(); ++i) {
    const Eigen::Vector2d d = p_[i + 1] - p_[i];
    const double len2 = d.squaredNorm();
    const double a = len2 > 0.0 ? std::clamp((xy - p_[i]).dot(d) / len2, 0.0, 1.0) : 0.0;
    const double e = (p_[i] + a * d - xy).squaredNorm();
    if (e < best_d) best_d = e, best_s = s_[i] + a * std::sqrt(len2);
  }
  return best_s;
}

std::vector<Eigen::Vector2d> Route::waypoints(double spacing, double until) const {
  until = std::min(until, length());
  std::vector<Eigen::Vector2d> out;
  const int n = std::max(1, int(std::ceil(until / spacing - 1e-9)));
  for (int k = 0; k <= n; ++k) out.push_back(point(std::min(until, k * until / n)));
  return out;
}

}  // namespace sylva::navigation
