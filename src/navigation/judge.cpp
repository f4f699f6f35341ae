#include "sylva/navigation/judge.hpp"

#include <algorithm>
#include <cmath>

#include "sylva/core/voxel_key.hpp"

namespace sylva::navigation {
namespace {

// The 1 m bucket of the rigid discs: the project's voxel key of a 1 m cell at z = 0.
std::uint64_t bucket(int bx, int by) { return pack_key(bx, by, 0); }

}  // namespace

CollisionJudge::CollisionJudge(std::vector<sim::ObstacleDisc> rigid, Footprint footprint)
    : rigid_(std::move(rigid)), footprint_(footprint) {
  for (std::uint32_t i = 0; i < rigid_.size(); ++i) {
    const sim::ObstacleDisc& d = rigid_[i];
    buckets_[bucket(voxel_coordinate(d.center.x(), 1.0), voxel_coordinate(d.center.y(), 1.0))].push_back(i);
    max_radius_ = std::max(max_radius_, d.radius);
  }
}

// Disc against the footprint rectangle: the disc centre in the base frame, clamped to the rectangle.
bool CollisionJudge::touches(const PlatformState& s, const sim::ObstacleDisc& d) const {
  const Eigen::Vector2d r = d.center - s.xy();
  const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
  const Eigen::Vector2d local(c * r.x() + sn * r.y(), -sn * r.x() + c * r.y());
  const Eigen::Vector2d half(0.5 * footprint_.length, 0.5 * footprint_.width);
  const Eigen::Vector2d nearest = local.cwiseMax(-half).cwiseMin(half);
  return (local - nearest).squaredNorm() < d.radius * d.radius;
}

std::optional<sim::ObstacleDisc> CollisionJudge::contact(const PlatformState& s, const std::vector<sim::ObstacleDisc>& moving) const {
  for (const sim::ObstacleDisc& d : moving)
    if (touches(s, d)) return d;
  const double reach = 0.5 * std::hypot(footprint_.length, footprint_.width) + max_radius_;
  const int x0 = voxel_coordinate(s.x - reach, 1.0), x1 = voxel_coordinate(s.x + reach, 1.0);
  const int y0 = voxel_coordinate(s.y - reach, 1.0), y1 = voxel_coordinate(s.y + reach, 1.0);
  for (int bx = x0; bx <= x1; ++bx)
    for (int by = y0; by <= y1; ++by) {
      const auto it = buckets_.find(bucket(bx, by));
      if (it == buckets_.end()) continue;
      for (std::uint32_t i : it->second)
        if (touches(s, rigid_[i])) return rigid_[i];
    }
  return std::nullopt;
}

void InterventionLog::start(double t, const PlatformState& truth, const std::string& kind, const std::string& object) {
  events_.push_back({t, truth.xy(), kind, object});
  // The point back_m back along the driven path (the start of the path if it is shorter).
  double back = 0.0;
  std::size_t k = driven_.size();
  while (k > 1 && back < config_.back_m) back += (driven_[k - 1] - driven_[k - 2]).norm(), --k;
  target_ = driven_.empty() ? truth.xy() : driven_[k - 1];
  driven_.resize(k);  // the path driven back over is not driven again
}

void InterventionLog::observe(double t, const PlatformState& truth, double progress, bool collision, const std::string& object) {
  if (operator_active()) {
    best_t_ = t;  // the stuck clock starts again when autonomy resumes
    return;
  }
  if (driven_.empty() || (truth.xy() - driven_.back()).norm() >= 0.1) driven_.push_back(truth.xy());
  if (progress > best_progress_ + config_.progress_m) best_progress_ = progress, best_t_ = t;
  if (collision) start(t, truth, "collision", object);
  else if (t - best_t_ >= config_.stuck_s) start(t, truth, "stuck", {});
}

std::optional<VelocityCommand> InterventionLog::operator_command(const PlatformState& truth, const PlatformLimits& limits) {
  if (!target_) return std::nullopt;
  const Eigen::Vector2d d = *target_ - truth.xy();
  if (d.norm() < 0.15) {
    target_.reset();  // back in place: autonomy resumes (best_t_ was reset at the start)
    return std::nullopt;
  }
  const double c = std::cos(truth.yaw), s = std::sin(truth.yaw);
  const Eigen::Vector2d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  const double v = -std::min(config_.operator_speed, limits.max_reverse);
  // The arc through the target tangent to the heading, driven backwards (kappa = 2 y / L^2).
  const double kappa = local.x() < 0.0 ? 2.0 * local.y() / std::max(local.squaredNorm(), 1e-6) : 0.0;
  return VelocityCommand{v, std::clamp(v * kappa, -limits.max_yaw_rate, limits.max_yaw_rate)};
}

std::size_t InterventionLog::collisions() const {
  return std::size_t(std::count_if(events_.begin(), events_.end(), [](const Intervention& e) { return e.kind == "collision"; }));
}
std::size_t InterventionLog::stuck() const { return events_.size() - collisions(); }

}  // namespace sylva::navigation
