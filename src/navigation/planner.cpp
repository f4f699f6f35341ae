#include "sylva/navigation/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace sylva::navigation {
namespace {

struct Open {
  float f;
  std::uint32_t s;
  bool operator>(const Open& o) const { return f > o.f || (f == o.f && s > o.s); }  // deterministic ties
};

// Cost of entering cell s: its inflated cost, or escape_cost for lethal cells near the start.
float entry_cost(const CostGrid& g, int i, int j, const Eigen::Vector2d& start, const PlannerConfig& c) {
  const float v = g.cost_at(i, j);
  if (std::isfinite(v)) return v;
  return (g.center(i, j) - start).norm() <= c.escape_m ? float(c.escape_cost) : v;
}

}  // namespace

Path plan_path(const CostGrid& g, const Eigen::Vector2d& start, const Eigen::Vector2d& goal, const PlannerConfig& c) {
  Path path;
  const Eigen::Vector2i s0 = g.index(start);
  if (!g.inside(s0.x(), s0.y())) return path;
  Eigen::Vector2i gi = g.index(goal);
  gi = gi.cwiseMax(0).cwiseMin(g.n - 1);  // a goal beyond the window: its nearest cell
  const Eigen::Vector2d goal_c = g.center(gi.x(), gi.y());
  const std::size_t N = std::size_t(g.n) * g.n;
  std::vector<float> dist(N, std::numeric_limits<float>::infinity());
  std::vector<std::uint32_t> parent(N, std::uint32_t(-1));
  std::vector<std::uint8_t> closed(N, 0);
  auto id = [&](int i, int j) { return std::uint32_t(j * g.n + i); };
  auto h = [&](std::uint32_t s) { return float((g.center(int(s % g.n), int(s / g.n)) - goal_c).norm() / g.resolution); };
  std::priority_queue<Open, std::vector<Open>, std::greater<Open>> open;
  const std::uint32_t start_id = id(s0.x(), s0.y()), goal_id = id(gi.x(), gi.y());
  dist[start_id] = 0.f;
  open.push({h(start_id), start_id});
  std::uint32_t best = start_id;
  float best_h = h(start_id);
  while (!open.empty()) {
    const std::uint32_t s = open.top().s;
    open.pop();
    if (closed[s]) continue;
    closed[s] = 1;
    if (const float hs = h(s); hs < best_h) best_h = hs, best = s;
    if (s == goal_id) break;
    const int i = int(s % g.n), j = int(s / g.n);
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        if ((di == 0 && dj == 0) || !g.inside(i + di, j + dj)) continue;
        const float e = entry_cost(g, i + di, j + dj, start, c);
        if (!std::isfinite(e)) continue;
        const std::uint32_t t = id(i + di, j + dj);
        const float nd = dist[s] + e * ((di != 0 && dj != 0) ? float(M_SQRT2) : 1.f);
        if (nd < dist[t]) dist[t] = nd, parent[t] = s, open.push({nd + h(t), t});
      }
  }
  path.reaches_goal = best == goal_id;
  path.cost = dist[best];
  for (std::uint32_t s = best; s != std::uint32_t(-1); s = parent[s]) path.points.push_back(g.center(int(s % g.n), int(s / g.n)));
  std::reverse(path.points.begin(), path.points.end());
  path.points.front() = start;
  return path;
}

VelocityCommand pursue(const Path& path, const PlatformState& pose, const PlannerConfig& c) {
  if (path.points.size() < 2) return {};
  const Eigen::Vector2d p = pose.xy();
  std::size_t nearest = 0;
  for (std::size_t k = 1; k < path.points.size(); ++k)
    if ((path.points[k] - p).squaredNorm() < (path.points[nearest] - p).squaredNorm()) nearest = k;
  const double to_end = (path.points.back() - p).norm();
  if (to_end < 0.5 * c.resolution + 0.1) return {};  // at the end: stop
  std::size_t k = nearest;
  while (k + 1 < path.points.size() && (path.points[k] - p).norm() < c.lookahead_m) ++k;
  const Eigen::Vector2d d = path.points[k] - p;
  const double cy = std::cos(pose.yaw), sy = std::sin(pose.yaw);
  const Eigen::Vector2d local(cy * d.x() + sy * d.y(), -sy * d.x() + cy * d.y());
  const double alpha = std::atan2(local.y(), local.x());
  const double w_max = c.platform.max_yaw_rate;
  if (std::abs(alpha) > c.turn_in_place_rad) return {0.0, std::copysign(0.6 * w_max, alpha)};
  // Speed: cruise, lower in sharp turns and when the path ends (stop there at the braking limit).
  const double brake = std::sqrt(2.0 * 0.5 * c.platform.max_accel * std::max(0.0, to_end - 0.1));
  const double v = std::min({c.cruise_speed * (1.0 - 0.6 * std::abs(alpha) / c.turn_in_place_rad), brake, c.cruise_speed});
  const double kappa = 2.0 * std::sin(alpha) / std::max(local.norm(), 1e-3);
  return {v, std::clamp(v * kappa, -w_max, w_max)};
}

}  // namespace sylva::navigation
