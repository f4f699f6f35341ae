#include "sylva/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>

#include "sylva/sim/random.hpp"

namespace sylva::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// Uniform cubic B-spline in cumulative form: p = c0 + sum_k Bt_k (c_k - c_{k-1}).
// Equal control points give exactly constant value and exactly zero derivatives.
struct Basis {
  double b[3], d[3], dd[3];  // Bt_1..3 and their first/second derivatives in t
};

Basis basis(double u, double dt) {
  const double w = 1.0 - u, u2 = u * u;
  Basis B;
  B.b[0] = 1.0 - w * w * w / 6.0;
  B.b[1] = (1.0 + 3.0 * u + 3.0 * u2 - 2.0 * u2 * u) / 6.0;
  B.b[2] = u2 * u / 6.0;
  B.d[0] = 0.5 * w * w / dt;
  B.d[1] = (0.5 + u - u2) / dt;
  B.d[2] = 0.5 * u2 / dt;
  const double dt2 = dt * dt;
  B.dd[0] = -w / dt2;
  B.dd[1] = (1.0 - 2.0 * u) / dt2;
  B.dd[2] = u / dt2;
  return B;
}

template <class V>
void eval_spline(const Basis& B, const V& c0, const V& c1, const V& c2, const V& c3, V& p, V& dp, V& ddp) {
  const V d1 = c1 - c0, d2 = c2 - c1, d3 = c3 - c2;
  p = c0 + B.b[0] * d1 + B.b[1] * d2 + B.b[2] * d3;
  dp = B.d[0] * d1 + B.d[1] * d2 + B.d[2] * d3;
  ddp = B.dd[0] * d1 + B.dd[1] * d2 + B.dd[2] * d3;
}

// Quintic smoothstep e(x) (C2: e' = e'' = 0 at both ends) and its integral E(x).
double smoothstep(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}
double smoothstep_integral(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 0.5 + (x - 1.0);
  const double x2 = x * x;
  return x2 * x2 * (2.5 + x * (-3.0 + x));
}

double wrap_pi(double a) { return std::remainder(a, 2.0 * kPi); }

// Base-frame angular rate from ZYX Euler rates (R^T dR/dt = [omega]x) and its analytic derivative.
void euler_rates(const Eigen::Vector3d& e, const Eigen::Vector3d& de, const Eigen::Vector3d& dde,
                 Eigen::Vector3d& omega, Eigen::Vector3d& alpha) {
  const double sr = std::sin(e.x()), cr = std::cos(e.x()), sp = std::sin(e.y()), cp = std::cos(e.y());
  const double dr = de.x(), dp = de.y(), dy = de.z();
  omega.x() = dr - dy * sp;
  omega.y() = dp * cr + dy * sr * cp;
  omega.z() = -dp * sr + dy * cr * cp;
  alpha.x() = dde.x() - dde.z() * sp - dy * dp * cp;
  alpha.y() = dde.y() * cr - dp * dr * sr + dde.z() * sr * cp + dy * (dr * cr * cp - sr * sp * dp);
  alpha.z() = -dde.y() * sr - dp * dr * cr + dde.z() * cr * cp - dy * (dr * sr * cp + cr * sp * dp);
}

// Trail centre line resampled every kStep m, smoothed (rounded corners), with 3D arc
// length over the terrain so the ground speed is the nominal speed on slopes too.
class TrailPath {
 public:
  static constexpr double kStep = 0.1;

  TrailPath(const std::vector<Eigen::Vector2d>& trail, const Heightfield& terrain, double smooth_m) {
    std::vector<Eigen::Vector2d> raw{trail.front()};
    for (std::size_t i = 1; i < trail.size(); ++i) {
      const Eigen::Vector2d a = trail[i - 1], d = trail[i] - a;
      const double len = d.norm();
      if (len < 1e-9) continue;
      const int n = std::max(1, static_cast<int>(std::ceil(len / kStep)));
      for (int k = 1; k <= n; ++k) raw.push_back(a + (static_cast<double>(k) / n) * d);
    }
    // Moving average with a window that shrinks at the ends, so both end points stay exact.
    const int N = static_cast<int>(raw.size());
    const int W = std::max(0, static_cast<int>(std::lround(smooth_m / kStep)));
    std::vector<Eigen::Vector2d> prefix(N + 1, Eigen::Vector2d::Zero());
    for (int i = 0; i < N; ++i) prefix[i + 1] = prefix[i] + raw[i];
    xy_.resize(N);
    for (int i = 0; i < N; ++i) {
      const int w = std::min({W, i, N - 1 - i});
      xy_[i] = w == 0 ? raw[i] : Eigen::Vector2d((prefix[i + w + 1] - prefix[i - w]) / (2 * w + 1));
    }
    s_.assign(N, 0.0);
    double z_prev = terrain.height(xy_[0].x(), xy_[0].y());
    for (int i = 1; i < N; ++i) {
      const double z = terrain.height(xy_[i].x(), xy_[i].y());
      s_[i] = s_[i - 1] + std::hypot((xy_[i] - xy_[i - 1]).norm(), z - z_prev);
      z_prev = z;
    }
  }

  double length() const { return s_.back(); }

  Eigen::Vector2d point(double s) const {
    const auto [k, f] = locate(s);
    if (f == 0.0) return xy_[k];
    return xy_[k] + f * (xy_[k + 1] - xy_[k]);
  }

  // Unit tangent from a central chord of +-0.5 m.
  Eigen::Vector2d tangent(double s) const {
    Eigen::Vector2d d = point(std::min(s + 0.5, length())) - point(std::max(s - 0.5, 0.0));
    if (d.norm() < 1e-9 && xy_.size() > 1) d = xy_.back() - xy_.front();
    return d.norm() < 1e-9 ? Eigen::Vector2d::UnitX() : Eigen::Vector2d(d.normalized());
  }

 private:
  std::pair<std::size_t, double> locate(double s) const {
    if (s <= 0.0 || s_.size() < 2) return {0, 0.0};
    if (s >= s_.back()) return {s_.size() - 1, 0.0};
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(s_.begin(), s_.end(), s) - s_.begin()) - 1;
    const double ds = s_[k + 1] - s_[k];
    return {k, ds > 0.0 ? (s - s_[k]) / ds : 0.0};
  }

  std::vector<Eigen::Vector2d> xy_;
  std::vector<double> s_;
};

// Roll and pitch that put the base z axis on the terrain normal n for heading yaw:
// Rz(-yaw) n = (sin(p) cos(r), -sin(r), cos(p) cos(r)).
Eigen::Vector2d roll_pitch_from_normal(const Eigen::Vector3d& n, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector3d l(c * n.x() + s * n.y(), -s * n.x() + c * n.y(), n.z());
  return {-std::asin(std::clamp(l.y(), -1.0, 1.0)), std::atan2(l.x(), l.z())};
}


constexpr double kRamp = 2.0;  // s, C2 ramp from rest to the cruise speed and back

// Progress s(t) along the trail: C2 ramp up over kRamp after the standstill ts, cruise at vc;
// if the trail (usable length L) is too short, slow down (to at most half speed) and come
// to rest at its end. Loop: legs of ramp up, cruise, ramp down (C2, at rest at both ends),
// alternately out and back.
struct Progress {
  double ts = 0.0, L = 0.0, vc = 0.0;
  double t_stop = -1.0;  // < 0: never stops
  bool loop = false;
  double T_leg = 0.0;

  Progress(double length, double speed, double standstill, double duration, bool loop_wanted)
      : ts(standstill), L(length), vc(speed) {
    const double Tr = kRamp;
    if (speed > 0.0 && speed * Tr * smoothstep_integral((duration - ts) / Tr) > L) {
      const double T = duration - ts - Tr;
      vc = T > 0.0 ? std::clamp(L / T, 0.5 * speed, speed) : speed;
      t_stop = ts + Tr + L / vc;
    }
    loop = loop_wanted && speed > 0.0 && L >= speed * Tr;
    T_leg = loop ? L / speed + Tr : 0.0;
    if (loop) vc = speed, t_stop = -1.0;
  }

  double operator()(double t) const {
    const double Tr = kRamp;
    if (loop) {
      const double tau = std::max(0.0, t - ts);
      const double leg = std::floor(tau / T_leg), r = tau - leg * T_leg;
      const double s = std::clamp(vc * Tr * (smoothstep_integral(r / Tr) - smoothstep_integral((r - T_leg + Tr) / Tr)), 0.0, L);
      return std::fmod(leg, 2.0) == 0.0 ? s : L - s;
    }
    double s = vc * Tr * smoothstep_integral((t - ts) / Tr);
    if (t_stop >= 0.0) s -= vc * Tr * smoothstep_integral((t - t_stop + Tr) / Tr);
    return std::clamp(s, 0.0, L);
  }
};

// Seeded lateral wander off the trail centre (< 0.5 m), faded in over the first 5 m.
struct Wander {
  double a1, a2, l1, l2, ph1, ph2;
  double operator()(double s) const {
    return smoothstep(s / 5.0) * (a1 * std::sin(2.0 * kPi * s / l1 + ph1) + a2 * std::sin(2.0 * kPi * s / l2 + ph2));
  }
};

Wander draw_wander(Rng& rng, Platform platform) {
  const double amp = platform == Platform::Harvester ? 0.5 : 1.0;
  Wander w;
  w.a1 = 0.2 * amp, w.a2 = (platform == Platform::Backpack ? 0.1 : 0.05) * amp;
  w.l1 = rng.uniform(15.0, 30.0), w.l2 = rng.uniform(5.0, 10.0);
  w.ph1 = rng.uniform(0.0, 2.0 * kPi), w.ph2 = rng.uniform(0.0, 2.0 * kPi);
  return w;
}

// Yaw from the path tangent (chord of neighbouring control points), unwrapped; held when
// the chord vanishes (at rest, up to control point K + 2).
void heading_along_path(std::vector<Eigen::Vector3d>& rpy, const std::vector<Eigen::Vector3d>& pos,
                        const std::vector<double>& s_ctrl, const TrailPath& path, int K) {
  const int n = static_cast<int>(pos.size());
  const Eigen::Vector2d t0 = path.tangent(0.0);
  double yaw = std::atan2(t0.y(), t0.x());
  for (int j = 0; j < n; ++j) {
    if (j > K + 2) {
      Eigen::Vector2d d = (pos[std::min(j + 1, n - 1)] - pos[j - 1]).head<2>();
      if (s_ctrl[std::min(j + 1, n - 1)] < s_ctrl[j - 1]) d = -d;  // loop: backing along the trail
      if (d.norm() > 1e-6) yaw += wrap_pi(std::atan2(d.y(), d.x()) - yaw);
    }
    rpy[j].z() = yaw;
  }
}

// Backpack: small random roll/pitch sway (AR(1), |.| < 2.5 deg), faded in with the walk,
// and occasional look-arounds: raised-cosine yaw bumps out and back, peak rate <= 0.7
// max_yaw_rate, none while stopping at the trail's end.
void backpack_motion(std::vector<Eigen::Vector3d>& rpy, Rng& rng, double dt, const Progress& progress,
                     double duration, double max_yaw_rate) {
  const int n = static_cast<int>(rpy.size());
  const double ts = progress.ts, Tr = kRamp, t_stop = progress.t_stop;
  const double deg = kPi / 180.0, rho = 0.8;
  double r = 0.0, q = 0.0;
  for (int j = 0; j < n; ++j) {
    r = rho * r + std::sqrt(1.0 - rho * rho) * 1.0 * deg * rng.normal();
    q = rho * q + std::sqrt(1.0 - rho * rho) * 1.0 * deg * rng.normal();
    const double env = smoothstep(((j - 2) * dt - ts) / Tr);
    rpy[j].x() = env * std::clamp(r, -2.5 * deg, 2.5 * deg);
    rpy[j].y() = env * std::clamp(q, -2.5 * deg, 2.5 * deg);
  }
  const double max_rate = max_yaw_rate > 0.0 ? max_yaw_rate : 1.0;
  double tb = ts + Tr + rng.uniform(3.0, 8.0);
  while (tb < duration) {
    const double A = (rng.uniform() < 0.5 ? -1.0 : 1.0) * rng.uniform(25.0, 60.0) * deg;
    const double T = std::max(4.0 * dt, std::abs(A) * kPi / (0.7 * max_rate));
    const bool walking = t_stop < 0.0 || tb + T < t_stop - Tr;  // not while stopping
    for (int j = 0; j < n && walking; ++j) {
      const double x = ((j - 2) * dt - tb) / T;
      if (x > 0.0 && x < 1.0) rpy[j].z() += 0.5 * A * (1.0 - std::cos(2.0 * kPi * x));
    }
    tb += T + rng.uniform(8.0, 20.0);
  }
}

void follow_terrain(std::vector<Eigen::Vector3d>& rpy, const std::vector<Eigen::Vector3d>& pos,
                    const Heightfield& terrain, double half) {
  for (std::size_t j = 0; j < pos.size(); ++j) {
    const Eigen::Vector2d rp = terrain_roll_pitch(terrain, pos[j].head<2>(), rpy[j].z(), half);
    rpy[j].x() = rp.x();
    rpy[j].y() = rp.y();
  }
}

}  // namespace

Eigen::Vector2d terrain_roll_pitch(const Heightfield& terrain, const Eigen::Vector2d& xy, double yaw, double half) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector2d f(c * half, s * half), l(-s * half, c * half);
  Eigen::Vector3d nsum = terrain.normal(xy.x(), xy.y());
  for (const Eigen::Vector2d& o : {f, Eigen::Vector2d(-f), l, Eigen::Vector2d(-l)})
    nsum += terrain.normal(xy.x() + o.x(), xy.y() + o.y());
  return roll_pitch_from_normal(nsum.normalized(), yaw);
}

PlatformTrajectory PlatformTrajectory::from_control_points(const std::vector<Eigen::Vector3d>& positions,
                                                           const std::vector<Eigen::Vector3d>& rpy, double knot_dt) {
  if (positions.size() != rpy.size() || positions.size() < 4)
    throw std::invalid_argument("PlatformTrajectory: need >= 4 position and rpy control points, equally many");
  if (!(knot_dt > 0.0)) throw std::invalid_argument("PlatformTrajectory: knot_dt must be > 0");
  PlatformTrajectory tr;
  tr.pos_ctrl_ = positions;
  tr.rpy_ctrl_ = rpy;
  tr.knot_dt_ = knot_dt;
  tr.duration_ = static_cast<double>(positions.size() - 3) * knot_dt;
  tr.config_.bob_amplitude_m = 0.0;  // no gait terms
  tr.config_.yaw_sway_amplitude_rad = 0.0;
  return tr;
}

MotionState PlatformTrajectory::at(double t) const {
  t = std::clamp(t, 0.0, duration_);
  const int n = static_cast<int>(pos_ctrl_.size());
  const int i = std::clamp(static_cast<int>(std::floor(t / knot_dt_)), 0, n - 4);
  const double u = std::clamp(t / knot_dt_ - i, 0.0, 1.0);
  const Basis B = basis(u, knot_dt_);

  Eigen::Vector3d p, v, a, e, de, dde;
  eval_spline(B, pos_ctrl_[i], pos_ctrl_[i + 1], pos_ctrl_[i + 2], pos_ctrl_[i + 3], p, v, a);
  eval_spline(B, rpy_ctrl_[i], rpy_ctrl_[i + 1], rpy_ctrl_[i + 2], rpy_ctrl_[i + 3], e, de, dde);

  // Backpack gait (analytic): bob on z and sway on yaw, scaled by a C2 walking-intensity
  // spline g(t) whose control points are the horizontal knot speeds / nominal speed, so
  // the gait is exactly zero at rest and fades in and out with the walking speed.
  const bool bob = config_.bob_amplitude_m != 0.0 && config_.bob_frequency_hz > 0.0;
  const bool sway = config_.yaw_sway_amplitude_rad != 0.0 && config_.yaw_sway_frequency_hz > 0.0;
  if ((bob || sway) && config_.speed_mps > 0.0) {
    auto w = [&](int j) {
      j = std::clamp(j, 1, n - 1);
      const double d = (pos_ctrl_[j] - pos_ctrl_[j - 1]).head<2>().norm();
      return std::min(1.0, d / (knot_dt_ * config_.speed_mps));
    };
    double g, dg, ddg;
    eval_spline(B, w(i), w(i + 1), w(i + 2), w(i + 3), g, dg, ddg);
    // f(t) = A g(t) sin(W t): f' = A (g' S + g W C), f'' = A (g'' S + 2 g' W C - g W^2 S).
    auto gait = [&](double A, double hz, double& f, double& df, double& ddf) {
      const double W = 2.0 * kPi * hz, S = std::sin(W * t), C = std::cos(W * t);
      f = A * g * S;
      df = A * (dg * S + g * W * C);
      ddf = A * (ddg * S + 2.0 * dg * W * C - g * W * W * S);
    };
    double f, df, ddf;
    if (bob) {
      gait(config_.bob_amplitude_m, config_.bob_frequency_hz, f, df, ddf);
      p.z() += f, v.z() += df, a.z() += ddf;
    }
    if (sway) {
      gait(config_.yaw_sway_amplitude_rad, config_.yaw_sway_frequency_hz, f, df, ddf);
      e.z() += f, de.z() += df, dde.z() += ddf;
    }
  }

  MotionState s;
  s.t = t;
  s.pose = SE3(SO3::from_rpy(e.x(), e.y(), e.z()), p);
  s.velocity = v;
  s.acceleration = a;
  euler_rates(e, de, dde, s.omega, s.alpha);
  return s;
}

PlatformTrajectory PlatformTrajectory::plan(const World& world, Platform platform, const TrajectoryConfig& config,
                                            double duration_s, std::uint64_t seed) {
  if (world.trails.empty() || world.trails.front().empty())
    throw std::invalid_argument("PlatformTrajectory::plan: the world has no trail");
  Rng rng(seed);
  const bool backpack = platform == Platform::Backpack;
  const double ts = std::max(0.0, config.standstill_s);
  const double duration = std::max(duration_s, ts);

  // Knots every ~0.5 s, with the standstill an exact number K of segments.
  const int K = ts > 0.0 ? std::max(1, static_cast<int>(std::lround(ts / 0.5))) : 0;
  const double dt = K > 0 ? ts / K : 0.5;
  const int n = std::max(4, static_cast<int>(std::ceil(duration / dt - 1e-9)) + 3);

  const double smooth_m = platform == Platform::Harvester ? 3.0 : platform == Platform::Ugv ? 2.0 : 1.5;
  const TrailPath path(world.trails.front(), world.terrain, smooth_m);
  const Progress progress(std::max(0.0, path.length() - 0.5), std::max(0.0, config.speed_mps), ts, duration,
                          config.loop);
  const Wander wander = draw_wander(rng, platform);

  // Control point j sits at time t_j = (j - 2) dt: points 0..K+2 lie at s = 0, so the
  // first K segments ([0, ts]) are exactly at rest.
  std::vector<Eigen::Vector3d> pos(n), rpy(n, Eigen::Vector3d::Zero());
  std::vector<double> s_ctrl(n);
  for (int j = 0; j < n; ++j) {
    const double s = s_ctrl[j] = progress((j - 2) * dt);
    const Eigen::Vector2d tng = path.tangent(s);
    const Eigen::Vector2d xy = path.point(s) + wander(s) * Eigen::Vector2d(-tng.y(), tng.x());
    pos[j] = Eigen::Vector3d(xy.x(), xy.y(), world.terrain.height(xy.x(), xy.y()) + config.base_height_m);
  }
  heading_along_path(rpy, pos, s_ctrl, path, K);

  TrajectoryConfig cfg = config;
  if (backpack) {
    backpack_motion(rpy, rng, dt, progress, duration, config.max_yaw_rate);
  } else {
    follow_terrain(rpy, pos, world.terrain, platform == Platform::Harvester ? 1.5 : 0.4);
    cfg.bob_amplitude_m = 0.0;  // the gait terms are the backpack's
    cfg.yaw_sway_amplitude_rad = 0.0;
  }

  PlatformTrajectory tr = from_control_points(pos, rpy, dt);
  tr.duration_ = duration;
  tr.config_ = cfg;
  return tr;
}

}  // namespace sylva::sim
