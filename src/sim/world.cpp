#include "sylva/sim/world.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "sylva/core/error.hpp"
#include "sylva/sim/random.hpp"

namespace sylva::sim {

// ---------------------------------------------------------------------------
// Heightfield, trails, person: the small public API.

double Heightfield::height(double x, double y) const {
  if (nx <= 0 || ny <= 0 || z.size() < std::size_t(nx) * std::size_t(ny)) return 0.0;
  const double fx = std::clamp((x - origin.x()) / cell, 0.0, double(nx - 1));
  const double fy = std::clamp((y - origin.y()) / cell, 0.0, double(ny - 1));
  const int ix = std::min(int(fx), std::max(nx - 2, 0)), iy = std::min(int(fy), std::max(ny - 2, 0));
  const int ix1 = std::min(ix + 1, nx - 1), iy1 = std::min(iy + 1, ny - 1);
  const double tx = fx - ix, ty = fy - iy;
  const double z00 = z[iy * nx + ix], z10 = z[iy * nx + ix1], z01 = z[iy1 * nx + ix], z11 = z[iy1 * nx + ix1];
  return (1 - ty) * ((1 - tx) * z00 + tx * z10) + ty * ((1 - tx) * z01 + tx * z11);
}

Eigen::Vector3d Heightfield::normal(double x, double y) const {
  if (nx < 2 || ny < 2 || z.size() < std::size_t(nx) * std::size_t(ny)) return Eigen::Vector3d::UnitZ();
  const double fx = std::clamp((x - origin.x()) / cell, 0.0, double(nx - 1));
  const double fy = std::clamp((y - origin.y()) / cell, 0.0, double(ny - 1));
  const int ix = std::min(int(fx), nx - 2), iy = std::min(int(fy), ny - 2);
  const double tx = fx - ix, ty = fy - iy;
  const double z00 = z[iy * nx + ix], z10 = z[iy * nx + ix + 1], z01 = z[(iy + 1) * nx + ix],
               z11 = z[(iy + 1) * nx + ix + 1];
  const double dzdx = ((1 - ty) * (z10 - z00) + ty * (z11 - z01)) / cell;
  const double dzdy = ((1 - tx) * (z01 - z00) + tx * (z11 - z10)) / cell;
  return Eigen::Vector3d(-dzdx, -dzdy, 1.0).normalized();
}

namespace {

double segment_distance(const Eigen::Vector2d& q, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                        double* t_out = nullptr) {
  const Eigen::Vector2d ab = b - a;
  const double L2 = ab.squaredNorm();
  const double t = L2 > 0 ? std::clamp((q - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
  if (t_out) *t_out = t;
  return (q - (a + t * ab)).norm();
}

}  // namespace

double World::trail_distance(double x, double y) const {
  double best = std::numeric_limits<double>::infinity();
  const Eigen::Vector2d q(x, y);
  for (const auto& trail : trails) {
    if (trail.size() == 1) best = std::min(best, (q - trail[0]).norm());
    for (std::size_t i = 0; i + 1 < trail.size(); ++i)
      best = std::min(best, segment_distance(q, trail[i], trail[i + 1]));
  }
  return best;
}

SE3 WalkingPerson::pose_at(double t, const Heightfield& terrain) const {
  const Eigen::Vector2d d = b - a;
  const double L = d.norm();
  Eigen::Vector2d pos = a;
  Eigen::Vector2d dir = L > 0 ? Eigen::Vector2d(d / L) : Eigen::Vector2d::UnitX();
  if (L > 0 && speed > 0) {
    // Ping-pong with period 2L/speed: out along a->b, then back, turning on the spot.
    const double period = 2.0 * L;
    double s = std::fmod(t * speed, period);
    if (s < 0) s += period;
    if (s <= L) {
      pos = a + s * dir;
    } else {
      pos = a + (period - s) * dir;
      dir = -dir;
    }
  }
  const double yaw = std::atan2(dir.y(), dir.x());
  const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return SE3(q, Eigen::Vector3d(pos.x(), pos.y(), terrain.height(pos.x(), pos.y())));
}

// ---------------------------------------------------------------------------
// Generation helpers.

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;


// Stream ids (never reuse one for another purpose).
enum Stream : std::uint64_t {
  kTerrain = 1,
  kMicro,
  kTrail,
  kTreePlace,
  kTreeShape,
  kShrub,
  kGrass,
  kRock,
  kDeadwood,
  kOverhang,
  kStone,
  kLeaves,
  kOpen
};

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Value noise: Gaussian values on a square lattice, C2 (quintic) interpolation.
class ValueNoise {
 public:
  ValueNoise(Rng& rng, double x0, double extent, double cell) : x0_(x0), cell_(cell) {
    n_ = int(std::ceil(extent / cell)) + 3;
    v_.resize(std::size_t(n_) * n_);
    for (double& v : v_) v = rng.normal();
  }
  double operator()(double x, double y) const {
    const double fx = std::clamp((x - x0_) / cell_, 0.0, n_ - 1.001),
                 fy = std::clamp((y - x0_) / cell_, 0.0, n_ - 1.001);
    const int ix = int(fx), iy = int(fy);
    const double tx = fade(fx - ix), ty = fade(fy - iy);
    const double a = v_[iy * n_ + ix], b = v_[iy * n_ + ix + 1], c = v_[(iy + 1) * n_ + ix],
                 d = v_[(iy + 1) * n_ + ix + 1];
    return (1 - ty) * ((1 - tx) * a + tx * b) + ty * ((1 - tx) * c + tx * d);
  }

 private:
  static double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
  double x0_, cell_;
  int n_ = 0;
  std::vector<double> v_;
};

Eigen::Vector3f f3(const Eigen::Vector3d& v) { return v.cast<float>(); }

void add_cone(std::vector<Cone>& out, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r0, double r1,
              SemanticClass c) {
  Cone k;
  k.p0 = f3(p0), k.p1 = f3(p1);
  k.r0 = float(r0), k.r1 = float(r1);
  k.label = id(c);
  out.push_back(k);
}

void add_disc(std::vector<Disc>& out, const Eigen::Vector3d& c, const Eigen::Vector3d& n, double r, SemanticClass cls) {
  Disc d;
  d.center = f3(c), d.normal = f3(n.normalized());
  d.radius = float(r);
  d.label = id(cls);
  out.push_back(d);
}

// Polyline with cumulative arc length.
struct Polyline {
  std::vector<Eigen::Vector2d> p;
  std::vector<double> s;
  explicit Polyline(const std::vector<Eigen::Vector2d>& pts) : p(pts), s(pts.size(), 0.0) {
    for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
  }
  double length() const { return s.empty() ? 0.0 : s.back(); }
  std::size_t segment(double t) const {
    const auto it = std::upper_bound(s.begin(), s.end(), t);
    const std::size_t i = std::size_t(std::max<std::ptrdiff_t>(it - s.begin() - 1, 0));
    return std::min(i, p.size() - 2);
  }
  Eigen::Vector2d at(double t) const {
    if (p.size() < 2) return p.empty() ? Eigen::Vector2d::Zero() : p[0];
    const std::size_t i = segment(t);
    const double L = s[i + 1] - s[i];
    const double u = L > 0 ? std::clamp((t - s[i]) / L, 0.0, 1.0) : 0.0;
    return p[i] + u * (p[i + 1] - p[i]);
  }
  Eigen::Vector2d tangent(double t) const {
    if (p.size() < 2) return Eigen::Vector2d::UnitX();
    const std::size_t i = segment(t);
    return (p[i + 1] - p[i]).normalized();
  }
};

// Exact distance to a set of polylines for queries closer than `reach`
// (farther answers are clamped to reach); buckets make it O(1) per query.
class SegmentIndex {
 public:
  SegmentIndex(double x0, double extent, double cell, double reach) : x0_(x0), cell_(cell), reach_(reach) {
    n_ = std::max(1, int(std::ceil(extent / cell)));
    buckets_.resize(std::size_t(n_) * n_);
  }
  void add_polyline(const std::vector<Eigen::Vector2d>& pts) {
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) add(pts[i], pts[i + 1]);
  }
  void add(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const int id = int(segs_.size());
    segs_.push_back({a, b});
    const int i0 = cell_index(std::min(a.x(), b.x()) - reach_), i1 = cell_index(std::max(a.x(), b.x()) + reach_);
    const int j0 = cell_index(std::min(a.y(), b.y()) - reach_), j1 = cell_index(std::max(a.y(), b.y()) + reach_);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) buckets_[j * n_ + i].push_back(id);
  }
  double distance(const Eigen::Vector2d& q) const {
    double best = reach_;
    for (int k : buckets_[cell_index(q.y()) * n_ + cell_index(q.x())])
      best = std::min(best, segment_distance(q, segs_[k].first, segs_[k].second));
    return best;
  }

 private:
  int cell_index(double v) const { return std::clamp(int(std::floor((v - x0_) / cell_)), 0, n_ - 1); }
  double x0_, cell_, reach_;
  int n_ = 1;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> segs_;
  std::vector<std::vector<int>> buckets_;
};

// Points (tree bases) in buckets, for spacing checks.
class PointGrid {
 public:
  PointGrid(double x0, double extent, double cell) : x0_(x0), cell_(cell) {
    n_ = std::max(1, int(std::ceil(extent / cell)));
    buckets_.resize(std::size_t(n_) * n_);
  }
  void add(const Eigen::Vector2d& p, int id) { buckets_[idx(p.y()) * n_ + idx(p.x())].push_back(id); }
  // Calls fn(id) for every point in the buckets within r of q; fn returns false to stop.
  template <class Fn>
  bool for_near(const Eigen::Vector2d& q, double r, Fn&& fn) const {
    const int i0 = idx(q.x() - r), i1 = idx(q.x() + r), j0 = idx(q.y() - r), j1 = idx(q.y() + r);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        for (int k : buckets_[j * n_ + i])
          if (!fn(k)) return false;
    return true;
  }

 private:
  int idx(double v) const { return std::clamp(int(std::floor((v - x0_) / cell_)), 0, n_ - 1); }
  double x0_, cell_;
  int n_ = 1;
  std::vector<std::vector<int>> buckets_;
};

// ---------------------------------------------------------------------------
// Trails.

// A meandering centre line sampled every 1 m: heading = heading0 + sum of slow
// sinusoids in arc length (within +-0.8 rad, curvature radius >= ~7 m), steered away
// from the tile border so it stays `margin` inside. Stops after min_len once the far
// side (along `axis`) is reached; on small tiles it loops until min_len.
std::vector<Eigen::Vector2d> make_trail(Rng& rng, double half, const Eigen::Vector2d& start, double heading0, int axis,
                                        double min_len, double margin) {
  const double inner = half - margin - 3.0;  // steer before reaching the margin
  const double stop_at = half - margin - 5.0;
  for (int attempt = 0;; ++attempt) {
    std::array<double, 3> A{rng.uniform(0.3, 0.5), rng.uniform(0.12, 0.25), rng.uniform(0.02, 0.05)};
    std::array<double, 3> lambda{rng.uniform(60, 90), rng.uniform(20, 35), rng.uniform(9, 14)};
    std::array<double, 3> phase{rng.uniform(0, 2 * kPi), rng.uniform(0, 2 * kPi), rng.uniform(0, 2 * kPi)};
    std::vector<Eigen::Vector2d> pts{start};
    Eigen::Vector2d p = start;
    double corr = 0.0, len = 0.0;
    bool ok = true;
    while (len < 4000.0) {
      double theta = heading0 + corr;
      // Oscillates about heading0 (so the trail makes progress), starting exactly on it.
      const double fade = std::exp(-len / 20.0);
      for (int k = 0; k < 3; ++k)
        theta += A[k] * (std::sin(2 * kPi * len / lambda[k] + phase[k]) - fade * std::sin(phase[k]));
      Eigen::Vector2d dir(std::cos(theta), std::sin(theta));
      const Eigen::Vector2d ahead = p + 10.0 * dir;
      const bool far_ok = len + 15.0 >= min_len;  // allowed to run into the far side and stop
      bool out = false;
      for (int c = 0; c < 2; ++c) {
        if (c == axis && far_ok && ahead[c] > inner && dir[c] > 0) continue;
        if (std::abs(ahead[c]) > inner) out = true;
      }
      if (out) {
        // Turn towards the tile centre at up to 0.2 rad/m.
        const double cross = dir.x() * (-p.y()) - dir.y() * (-p.x());
        corr += cross >= 0 ? 0.2 : -0.2;
        theta += cross >= 0 ? 0.2 : -0.2;
        dir = Eigen::Vector2d(std::cos(theta), std::sin(theta));
      }
      p += dir;
      len += 1.0;
      pts.push_back(p);
      if (std::abs(p.x()) > half - margin || std::abs(p.y()) > half - margin) {
        ok = false;
        break;
      }
      if (len >= min_len && p[axis] >= stop_at) break;
    }
    if (ok || attempt >= 20) {
      // Only tiny tiles get here without ok: clamp, dropping repeated points.
      std::vector<Eigen::Vector2d> out;
      for (const auto& q : pts) {
        const Eigen::Vector2d c = q.cwiseMax(-(half - margin)).cwiseMin(half - margin);
        if (out.empty() || (c - out.back()).norm() > 1e-6) out.push_back(c);
      }
      if (out.size() < 2) out.push_back(out.back() + Eigen::Vector2d(std::cos(heading0), std::sin(heading0)));
      return out;
    }
  }
}

// ---------------------------------------------------------------------------
// Terrain.

struct TrailField {  // per terrain vertex: distance to one trail and the arc length of the nearest point
  std::vector<float> d, s;
};

TrailField trail_field(const Heightfield& hf, const Polyline& line, double reach) {
  TrailField f;
  const std::size_t n = std::size_t(hf.nx) * hf.ny;
  f.d.assign(n, float(reach));
  f.s.assign(n, 0.f);
  for (std::size_t i = 0; i + 1 < line.p.size(); ++i) {
    const Eigen::Vector2d a = line.p[i], b = line.p[i + 1];
    const int ix0 = std::max(0, int(std::floor((std::min(a.x(), b.x()) - reach - hf.origin.x()) / hf.cell)));
    const int ix1 = std::min(hf.nx - 1, int(std::ceil((std::max(a.x(), b.x()) + reach - hf.origin.x()) / hf.cell)));
    const int iy0 = std::max(0, int(std::floor((std::min(a.y(), b.y()) - reach - hf.origin.y()) / hf.cell)));
    const int iy1 = std::min(hf.ny - 1, int(std::ceil((std::max(a.y(), b.y()) + reach - hf.origin.y()) / hf.cell)));
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) {
        const Eigen::Vector2d q(hf.origin.x() + ix * hf.cell, hf.origin.y() + iy * hf.cell);
        double t;
        const double d = segment_distance(q, a, b, &t);
        const std::size_t k = std::size_t(iy) * hf.nx + ix;
        if (d < f.d[k]) {
          f.d[k] = float(d);
          f.s[k] = float(line.s[i] + t * (line.s[i + 1] - line.s[i]));
        }
      }
  }
  return f;
}

double grid_height(const std::vector<double>& h, const Heightfield& hf, double x, double y) {
  // Bilinear lookup on a double grid laid out like hf.
  const double fx = std::clamp((x - hf.origin.x()) / hf.cell, 0.0, double(hf.nx - 1));
  const double fy = std::clamp((y - hf.origin.y()) / hf.cell, 0.0, double(hf.ny - 1));
  const int ix = std::min(int(fx), hf.nx - 2), iy = std::min(int(fy), hf.ny - 2);
  const double tx = fx - ix, ty = fy - iy;
  const int nx = hf.nx;
  return (1 - ty) * ((1 - tx) * h[iy * nx + ix] + tx * h[iy * nx + ix + 1]) +
         ty * ((1 - tx) * h[(iy + 1) * nx + ix] + tx * h[(iy + 1) * nx + ix + 1]);
}

// Cuts the trail into the relief: across the trail the surface is flat at a
// longitudinally smoothed centre-line profile, blending back over a 5 m shoulder.
// Linear in h, so the later slope scaling commutes with it. Raises on_trail to the
// weight (1 on the trail) that damps micro-relief there.
void flatten_trail(std::vector<double>& h, std::vector<double>& on_trail, const Heightfield& hf, const Polyline& line,
                   const TrailField& f, double width) {
  const std::size_t n = line.p.size();
  std::vector<double> raw(n), prof(n);
  for (std::size_t i = 0; i < n; ++i) raw[i] = grid_height(h, hf, line.p[i].x(), line.p[i].y());
  const int w = 12;  // Gaussian sigma 4 samples (~4 m)
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 0, wsum = 0;
    for (int k = -w; k <= w; ++k) {
      const std::ptrdiff_t j = std::ptrdiff_t(i) + k;
      if (j < 0 || j >= std::ptrdiff_t(n)) continue;
      const double g = std::exp(-0.5 * (k / 4.0) * (k / 4.0));
      sum += g * raw[std::size_t(j)];
      wsum += g;
    }
    prof[i] = sum / wsum;
  }
  const double flat = width / 2 + 0.5, shoulder = flat + 5.0;
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double d = f.d[k];
    if (d >= shoulder) continue;
    const double s = f.s[k];
    const std::size_t i = line.segment(s);
    const double L = line.s[i + 1] - line.s[i];
    const double u = L > 0 ? std::clamp((s - line.s[i]) / L, 0.0, 1.0) : 0.0;
    const double target = (1 - u) * prof[i] + u * prof[i + 1];
    const double wgt = 1.0 - smoothstep(flat, shoulder, d);
    h[k] += wgt * (target - h[k]);
    on_trail[k] = std::max(on_trail[k], 1.0 - smoothstep(width / 2, width / 2 + 1.0, d));
  }
}

double max_slope(const std::vector<double>& h, const Heightfield& hf) {
  double g2 = 0.0;
  for (int iy = 1; iy + 1 < hf.ny; ++iy)
    for (int ix = 1; ix + 1 < hf.nx; ++ix) {
      const std::size_t k = std::size_t(iy) * hf.nx + ix;
      const double gx = (h[k + 1] - h[k - 1]) / (2 * hf.cell), gy = (h[k + hf.nx] - h[k - hf.nx]) / (2 * hf.cell);
      g2 = std::max(g2, gx * gx + gy * gy);
    }
  return std::sqrt(g2);
}

// ---------------------------------------------------------------------------
// Trees.

struct TreePlan {
  Eigen::Vector2d xy;
  double dbh = 0, height = 0, crown_base = 0;
  double lean = 0, lean_az = 0;
  bool conifer = true;
  double crown_radius = 0, clump_radius = 0;
  int branches = 0;
};

double base_radius(double dbh) { return 0.5 * dbh * 1.3; }  // butt flare

// Trunk radius at height z above the base: linear taper from breast height to
// 0.3x at the top, plus a butt flare that fades over the first ~0.6 m.
double trunk_radius(const TreePlan& t, double z) {
  const double rb = 0.5 * t.dbh;
  const double k = 0.7 / std::max(t.height - 1.3, 1.0);
  const double r = rb * std::max(0.3, 1.0 - k * (z - 1.3));
  return r * (1.0 + 0.35 * std::exp(-std::max(z, 0.0) / 0.4));
}

double crown_envelope(const TreePlan& t, double u) {  // u: 0 at crown base, 1 at the top
  if (t.conifer) return t.crown_radius * std::pow(std::max(0.0, 1.0 - u), 0.85) + 0.15;
  const double v = (u - 0.45) / 0.55;
  return t.crown_radius * std::sqrt(std::max(0.0, 1.0 - v * v)) + 0.15;
}

struct Clump {  // a cluster of leaves, filled last when the foliage budget is known
  Eigen::Vector3d centre;
  double radius;
  bool conifer;
};
double discs_wanted(const Clump& c) { return 22.0 * (c.radius / 0.5) * (c.radius / 0.5); }

struct TreeGeometry {
  Eigen::Vector3d base, axis;  // axis: unit, leaning
  Eigen::Vector3d bow_dir;
  double bow = 0;
  // A point on the (slightly bowed) trunk at height z above the base.
  Eigen::Vector3d at(double z, double height) const {
    const double t = std::clamp(z / height, 0.0, 1.0);
    return base + axis * (z / axis.z()) + bow_dir * (bow * std::sin(kPi * t));
  }
};

TreeGeometry tree_frame(const TreePlan& t, const Heightfield& hf, Rng& rng) {
  TreeGeometry g;
  g.base = {t.xy.x(), t.xy.y(), hf.height(t.xy.x(), t.xy.y())};
  g.axis =
      Eigen::Vector3d(std::sin(t.lean) * std::cos(t.lean_az), std::sin(t.lean) * std::sin(t.lean_az), std::cos(t.lean));
  const double az = rng.uniform(0, 2 * kPi);
  g.bow_dir = Eigen::Vector3d(std::cos(az), std::sin(az), 0.0);
  g.bow = rng.uniform(0.0, 0.012) * t.height;
  return g;
}

// Class rule for branches: below 2.5 m above the ground they are `stem`
// (trunk clutter a robot can hit), above they belong to the canopy.
SemanticClass branch_class(double z_above_ground) {
  return z_above_ground < 2.5 ? SemanticClass::Stem : SemanticClass::Canopy;
}

void leaf_clump(World& w, Rng& rng, const Eigen::Vector3d& c, double rc, int n, bool conifer) {
  // Uniform in the clump's ball (little overlap, so each disc adds cover); leaves and
  // needle clusters lean towards the light.
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d o;
    do o = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    while (o.squaredNorm() > 1.0);
    const double r = conifer ? rng.uniform(0.07, 0.13) : 0.08 + 0.07 * std::pow(rng.uniform(), 0.7);
    Eigen::Vector3d n3 = rng.unit_vector();
    n3.z() += conifer ? 0.5 : 1.0;
    add_disc(w.discs, c + rc * o, n3, r, SemanticClass::Canopy);
  }
}

// Woody parts of a tree; its foliage clumps go to `clumps`. `off_trail(xy)` says
// whether a point is clear of the driving corridor (low dead branches stay out of it).
template <class OffTrail>
void build_tree(World& w, const TreePlan& t, const TreeGeometry& g, Rng& rng, std::vector<Clump>& clumps,
                const OffTrail& off_trail) {
  // Trunk: butt flare segment, then ~2.5 m segments up to 97 % of the height (whole trunk = stem).
  std::vector<double> zs{-0.3, 0.4, 1.3};
  const int nseg = std::clamp(int(std::lround(t.height / 2.5)), 3, 12);
  for (int i = 1; i <= nseg; ++i) zs.push_back(1.3 + (0.97 * t.height - 1.3) * i / nseg);
  for (std::size_t i = 0; i + 1 < zs.size(); ++i)
    add_cone(w.cones, g.at(zs[i], t.height), g.at(zs[i + 1], t.height), trunk_radius(t, zs[i]),
             trunk_radius(t, zs[i + 1]), SemanticClass::Stem);

  // Low dead branches (1-2.5 m, 2-4 cm): the stem clutter a platform brushes against.
  if (t.crown_base > 1.3 && rng.chance(t.conifer ? 0.7 : 0.4)) {
    const int n = rng.integer(1, 4);
    for (int i = 0; i < n; ++i) {
      const double z = rng.uniform(1.0, std::min(2.5, t.crown_base));
      const double r = std::min(rng.uniform(0.02, 0.04), 0.5 * trunk_radius(t, z));
      const double az = rng.uniform(0, 2 * kPi), el = rng.uniform(-25, 10) * kDeg, len = rng.uniform(0.3, 1.5);
      const Eigen::Vector3d p0 = g.at(z, t.height);
      Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      if (!off_trail(Eigen::Vector2d((p0 + len * d).head<2>()))) d.head<2>() *= -1.0;  // grow away from the trail
      add_cone(w.cones, p0, p0 + len * d, r, 0.4 * r, SemanticClass::Stem);
    }
  }
  // Dead branches between 2.5 m and the crown base (conifers self-prune slowly).
  if (t.conifer && t.crown_base > 3.0) {
    const int n = rng.integer(0, 4);
    for (int i = 0; i < n; ++i) {
      const double z = rng.uniform(2.5, t.crown_base);
      const double r = std::min(rng.uniform(0.01, 0.025), 0.4 * trunk_radius(t, z));
      const double az = rng.uniform(0, 2 * kPi), el = rng.uniform(-20, 10) * kDeg, len = rng.uniform(0.3, 1.2);
      const Eigen::Vector3d p0 = g.at(z, t.height);
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      add_cone(w.cones, p0, p0 + len * d, r, 0.4 * r, branch_class(z + 0.5 * len * std::sin(el)));
    }
  }

  // Crown: branches from the trunk to the crown envelope, foliage clumps along them.
  const double az0 = rng.uniform(0, 2 * kPi);
  for (int i = 0; i < t.branches; ++i) {
    const double u = (i + rng.uniform(0.1, 0.9)) / t.branches * 0.92;
    const double z = t.crown_base + u * (t.height - t.crown_base);
    const double az = az0 + i * 2.39996 + 0.3 * rng.normal();  // golden angle phyllotaxis
    const double el = (t.conifer ? rng.uniform(-15, 15) : rng.uniform(25, 55)) * kDeg;
    const double reach = crown_envelope(t, u) * rng.uniform(0.75, 1.05);
    const double len = reach / std::cos(el);
    const double r0 = std::min(0.5 * trunk_radius(t, z), 0.012 + 0.06 * t.dbh * std::sqrt(1.0 - u));
    const Eigen::Vector3d h(std::cos(az), std::sin(az), 0.0);
    const Eigen::Vector3d d1 = std::cos(el) * h + std::sin(el) * Eigen::Vector3d::UnitZ();
    const double el2 = el - (t.conifer ? 15 : 20) * kDeg;  // outer part droops / flattens
    const Eigen::Vector3d d2 = std::cos(el2) * h + std::sin(el2) * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d p0 = g.at(z, t.height), p1 = p0 + 0.55 * len * d1, p2 = p1 + 0.45 * len * d2;
    const double gz = g.base.z();
    add_cone(w.cones, p0, p1, r0, 0.5 * r0, branch_class(0.5 * (p0.z() + p1.z()) - gz));
    add_cone(w.cones, p1, p2, 0.5 * r0, 0.004, branch_class(0.5 * (p1.z() + p2.z()) - gz));
    Eigen::Vector3d c3 = p0 + 0.4 * len * d1;
    if (!t.conifer) {
      // Broadleaf: a side twig from the fork carries the third clump.
      const double az2 = az + (rng.chance(0.5) ? 1 : -1) * rng.uniform(30, 60) * kDeg;
      const Eigen::Vector3d d3(std::cos(el) * std::cos(az2), std::cos(el) * std::sin(az2), std::sin(el));
      c3 = p1 + 0.4 * len * d3;
      add_cone(w.cones, p1, c3, 0.35 * r0, 0.004, branch_class(0.5 * (p1.z() + c3.z()) - gz));
    }
    const double rc = t.clump_radius;
    clumps.push_back({p2, rc, t.conifer});
    clumps.push_back({p1 + 0.4 * (p2 - p1), rc * 0.85, t.conifer});
    clumps.push_back({c3, rc * 0.8, t.conifer});
  }
  clumps.push_back(
      {g.at(t.height, t.height) - 0.3 * t.clump_radius * Eigen::Vector3d::UnitZ(), t.clump_radius, t.conifer});
}

// ---------------------------------------------------------------------------
// Rocks: perturbed icospheres.

void icosphere(std::vector<Eigen::Vector3d>& v, std::vector<Eigen::Vector3i>& f, int subdivisions) {
  const double p = (1 + std::sqrt(5.0)) / 2;
  v = {{-1, p, 0},  {1, p, 0},  {-1, -p, 0}, {1, -p, 0}, {0, -1, p},  {0, 1, p},
       {0, -1, -p}, {0, 1, -p}, {p, 0, -1},  {p, 0, 1},  {-p, 0, -1}, {-p, 0, 1}};
  for (auto& x : v) x.normalize();
  f = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
       {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
       {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = int(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> g;
    for (const auto& t : f) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      g.emplace_back(t[0], a, c), g.emplace_back(t[1], b, a), g.emplace_back(t[2], c, b), g.emplace_back(a, b, c);
    }
    f = std::move(g);
  }
}

// ---------------------------------------------------------------------------
// The generator's phases, in the order generate_world runs them. Each phase draws
// from its own random stream (so one phase can change without reshuffling the
// others); only the tree shapes share one stream, kTreeShape, from planning to building.

int count_on_tile(double per_ha, double area_ha) { return int(std::lround(std::max(per_ha, 0.0) * area_ha)); }

// The tile as the phases lay it out: later phases keep clear of the trails, the footpath
// and the trees that earlier ones placed.
struct Site {
  explicit Site(const WorldConfig& c)
      : cfg(c),
        size(c.size_m),
        half(size / 2),
        area_ha(size * size / 1e4),
        tw(std::max(c.trail_width_m, 0.0)),
        lo(-half, -half),
        near_trail(-half, size, 4.0, 12.0),
        tree_grid(-half, size, 3.0) {}

  const WorldConfig& cfg;
  double size, half, area_ha;
  double tw;                    // trail width
  Eigen::Vector2d lo;           // the tile's south-west corner
  std::vector<Polyline> lines;  // trail centre lines with arc length
  SegmentIndex near_trail;      // distance to the trails, exact up to 12 m
  Eigen::Vector2d path_a{1e9, 1e9}, path_b{1e9, 1e9};  // the person's footpath (far away without one)
  std::vector<TreePlan> plans;
  PointGrid tree_grid;  // indices into plans

  bool inside(const Eigen::Vector2d& q, double m) const {
    return std::abs(q.x()) <= half - m && std::abs(q.y()) <= half - m;
  }
  double footpath(const Eigen::Vector2d& q) const { return segment_distance(q, path_a, path_b); }
  // Whether q keeps gap(r) from every planned trunk of base radius r.
  template <class Gap>
  bool clear_of_trees(const Eigen::Vector2d& q, const Gap& gap) const {
    return tree_grid.for_near(q, gap(base_radius(cfg.dbh_max_m)), [&](int k) {
      const TreePlan& t = plans[std::size_t(k)];
      return (t.xy - q).norm() >= gap(base_radius(t.dbh));
    });
  }
  // Room for a trunk of base radius r: on the tile, off the trails and the footpath, 1.5 m from other trunks.
  bool tree_fits(const Eigen::Vector2d& q, double r) const {
    if (!inside(q, 0.0)) return false;
    if (near_trail.distance(q) < tw / 2 + 0.5 + r || footpath(q) < 1.0 + r) return false;
    return clear_of_trees(q, [&](double rb) { return 1.5 + r + rb; });
  }
  void add_tree(const TreePlan& t) {
    tree_grid.add(t.xy, int(plans.size()));
    plans.push_back(t);
  }
};

// --- Trails: the main one west -> east from (-size/2 + 20, 0); on tiles of 120 m and more
// a crossing one south -> north.
void lay_trails(World& w, Site& site) {
  Rng rng(site.cfg.seed, kTrail);
  const double half = site.half;
  const double margin = std::min(15.0, 0.3 * half);  // 15 m, less on tiles under 100 m
  if (site.cfg.straight_trail) {  // issue 24's corridor: a straight line every 1 m, nothing crossing
    std::vector<Eigen::Vector2d> line;
    for (double x = -half + std::clamp(site.cfg.trail_start_m, 1.0, site.size - margin - 2.0); x <= half - margin; x += 1.0)
      line.emplace_back(x, 0.0);
    w.trails.push_back(line);
  } else {
    const Eigen::Vector2d start(-half + std::min(20.0, 0.4 * half), 0.0);
    w.trails.push_back(make_trail(rng, half, start, 0.0, 0, 150.0, margin));
  }
  if (site.size >= 120 && !site.cfg.straight_trail) {
    const double xc = rng.uniform(-0.1, 0.3) * half;
    w.trails.push_back(make_trail(rng, half, {xc, -half + 20}, kPi / 2, 1, 0.0, margin));
  }
  for (const auto& t : w.trails) site.lines.emplace_back(t);
  for (const auto& t : w.trails) site.near_trail.add_polyline(t);
}

// --- Terrain.

// Large-scale relief: random plane waves, 60-220 m wavelengths, amplitude proportional
// to wavelength (every wave contributes a similar slope), plus a 25 m value-noise octave;
// zero mean, scaled to peak at relief_amplitude_m.
std::vector<double> large_relief(const Site& site, const Heightfield& hf) {
  Rng rng(site.cfg.seed, kTerrain);
  struct Wave {
    Eigen::Vector2d k;
    double amp, phase;
  };
  std::vector<Wave> waves;
  for (int i = 0; i < 6; ++i) {
    const double lambda = 60.0 * std::pow(220.0 / 60.0, rng.uniform()), dir = rng.uniform(0, 2 * kPi);
    waves.push_back({Eigen::Vector2d(std::cos(dir), std::sin(dir)) * (2 * kPi / lambda),
                     lambda * rng.uniform(0.5, 1.0), rng.uniform(0, 2 * kPi)});
  }
  ValueNoise mid(rng, -site.half - 30, site.size + 60, 25.0);
  const std::size_t nv = std::size_t(hf.nx) * hf.ny;
  std::vector<double> H(nv, 0.0);
  for (int iy = 0; iy < hf.ny; ++iy)
    for (int ix = 0; ix < hf.nx; ++ix) {
      const Eigen::Vector2d q(site.lo.x() + ix * hf.cell, site.lo.y() + iy * hf.cell);
      double h = 0;
      for (const auto& wv : waves) h += wv.amp * std::sin(wv.k.dot(q) + wv.phase);
      H[std::size_t(iy) * hf.nx + ix] = h + 10.0 * mid(q.x(), q.y());
    }
  double mean = 0, peak = 0;
  for (double h : H) mean += h;
  mean /= double(nv);
  for (double& h : H) peak = std::max(peak, std::abs(h -= mean));
  const double scale = peak > 0 ? site.cfg.relief_amplitude_m / peak : 0.0;
  for (double& h : H) h *= scale;
  return H;
}

// Trails cut into the relief, then the slope cap, which applies to the relief as cut
// (scaling commutes with flattening, so the trails stay flat across).
void cut_trails(std::vector<double>& H, std::vector<double>& on_trail, const Site& site, const Heightfield& hf) {
  // The main trail last: it stays flat across at the junction, the crossing trail takes
  // the main trail's grade there.
  for (std::size_t k = site.lines.size(); k-- > 0;)
    flatten_trail(H, on_trail, hf, site.lines[k], trail_field(hf, site.lines[k], site.tw / 2 + 6.0), site.tw);
  if (site.cfg.trail_bank_m > 0.0 && !site.lines.empty()) {  // the corridor's banks beside the main trail
    const double flat = site.tw / 2 + 0.5;
    const TrailField f = trail_field(hf, site.lines[0], flat + 3.5);
    for (std::size_t k = 0; k < H.size(); ++k) H[k] += site.cfg.trail_bank_m * smoothstep(flat, flat + 3.0, f.d[k]);
  }
  const double g = max_slope(H, hf), gmax = std::tan(std::clamp(site.cfg.max_slope_deg, 0.0, 89.0) * kDeg);
  if (g > gmax) {
    const double s = gmax / g;
    for (double& h : H) h *= s;
  }
}

// Micro-relief on top: value noise correlated over ~1 m, scaled to the requested std,
// damped to 30 % on the compacted trail surface.
void add_micro_relief(Heightfield& hf, const std::vector<double>& H, const std::vector<double>& on_trail,
                      const Site& site) {
  Rng rng(site.cfg.seed, kMicro);
  ValueNoise micro(rng, -site.half - 2, site.size + 4, 1.0);
  const std::size_t nv = H.size();
  std::vector<double> m(nv);
  double s2 = 0;
  for (int iy = 0; iy < hf.ny; ++iy)
    for (int ix = 0; ix < hf.nx; ++ix) {
      const double v = micro(site.lo.x() + ix * hf.cell, site.lo.y() + iy * hf.cell);
      m[std::size_t(iy) * hf.nx + ix] = v;
      s2 += v * v;
    }
  const double scale = s2 > 0 ? site.cfg.micro_relief_m / std::sqrt(s2 / double(nv)) : 0.0;
  hf.z.resize(nv);
  for (std::size_t k = 0; k < nv; ++k) hf.z[k] = float(H[k] + scale * m[k] * (1.0 - 0.7 * on_trail[k]));
}

// The bare earth: vertices every ~terrain_cell_m (adjusted to span the tile exactly).
void shape_terrain(World& w, const Site& site) {
  Heightfield& hf = w.terrain;
  hf.cell = site.cfg.terrain_cell_m;
  hf.nx = hf.ny = std::max(2, int(std::lround(site.size / hf.cell)) + 1);
  hf.cell = site.size / (hf.nx - 1);
  hf.origin = site.lo;
  std::vector<double> H = large_relief(site, hf);
  std::vector<double> on_trail(H.size(), 0.0);
  cut_trails(H, on_trail, site, hf);
  add_micro_relief(hf, H, on_trail, site);
}

// --- Walking person.

// Body in its own frame (feet at z = 0, facing +x), ~1.75 m tall. Round caps add r at the ends.
std::vector<Cone> person_body() {
  std::vector<Cone> b;
  const auto dyn = SemanticClass::Dynamic;
  for (double side : {-1.0, 1.0}) {
    add_cone(b, {0.0, 0.1 * side, 0.06}, {0.0, 0.1 * side, 0.48}, 0.055, 0.06, dyn);       // shin
    add_cone(b, {0.0, 0.1 * side, 0.48}, {0.0, 0.1 * side, 0.9}, 0.065, 0.08, dyn);        // thigh
    add_cone(b, {-0.04, 0.1 * side, 0.045}, {0.16, 0.1 * side, 0.045}, 0.045, 0.04, dyn);  // foot
    add_cone(b, {0.0, 0.23 * side, 1.40}, {0.04, 0.25 * side, 1.10}, 0.05, 0.045, dyn);    // upper arm
    add_cone(b, {0.04, 0.25 * side, 1.10}, {0.08, 0.25 * side, 0.84}, 0.045, 0.04, dyn);   // forearm
  }
  add_cone(b, {0.0, 0.0, 0.92}, {0.0, 0.0, 1.38}, 0.15, 0.18, dyn);     // torso
  add_cone(b, {0.0, 0.0, 1.45}, {0.0, 0.0, 1.53}, 0.05, 0.05, dyn);     // neck
  add_cone(b, {0.0, 0.0, 1.62}, {0.01, 0.0, 1.655}, 0.095, 0.09, dyn);  // head (caps make it round)
  return b;
}

// Crosses trail 0 about 30 m from its start, on a 20 m footpath that trees and the rest keep clear of.
void add_person(World& w, Site& site) {
  const Polyline& l = site.lines[0];
  const double s0 = std::min(30.0, 0.3 * l.length());
  const Eigen::Vector2d c = l.at(s0), t = l.tangent(s0), n(-t.y(), t.x());
  WalkingPerson p;
  p.a = c + 10.0 * n;
  p.b = c - 10.0 * n;
  p.speed = 1.2;
  site.path_a = p.a, site.path_b = p.b;
  p.body = person_body();
  w.people.push_back(std::move(p));
}

// --- Trees.

// The shape of a tree of diameter dbh at q (allometry with seeded spread).
TreePlan plan_tree(Rng& r, const Eigen::Vector2d& q, double dbh) {
  TreePlan t;
  t.xy = q;
  t.dbh = dbh;
  t.height = std::min(35.0, (1.3 + 40.0 * std::pow(dbh, 0.8)) * r.uniform(0.88, 1.12));
  t.crown_base = t.height * r.uniform(0.3, 0.6);
  t.lean = std::min(5.0, std::abs(r.normal()) * 2.0) * kDeg;
  t.lean_az = r.uniform(0, 2 * kPi);
  t.conifer = r.chance(0.6);
  t.crown_radius = (t.conifer ? 0.6 + 6.0 * dbh : 0.8 + 9.0 * dbh) * r.uniform(0.8, 1.2);
  t.clump_radius = std::clamp(0.2 + 0.12 * t.crown_radius, 0.25, 0.8);
  t.branches = std::max(4, int(std::lround(((t.conifer ? 14.0 : 9.0) + 20.0 * dbh) * r.uniform(0.8, 1.2))));
  return t;
}

// Skewed to small stems (many thin, few thick), as in a managed stand.
double draw_dbh(Rng& rng, const WorldConfig& cfg) {
  return cfg.dbh_min_m + (cfg.dbh_max_m - cfg.dbh_min_m) * std::pow(rng.uniform(), 2.0);
}

// Open land (WorldConfig::open_band_m): whether a tree placed at q is thinned out, drawn from its
// own stream so that closed forests (open_band_m 0) draw nothing here.
class OpenLand {
 public:
  explicit OpenLand(const Site& site)
      : site_(site), rng_(site.cfg.seed, kOpen),
        band_(rng_, -site.half - 10, site.size + 20, 30.0),
        keep_(site.cfg.stems_per_ha > 0 ? std::clamp(site.cfg.open_stems_per_ha / site.cfg.stems_per_ha, 0.0, 1.0) : 1.0) {}
  bool thinned(const Eigen::Vector2d& q) {
    if (site_.cfg.open_band_m <= 0) return false;
    double d = std::numeric_limits<double>::infinity();
    for (const Polyline& l : site_.lines)
      for (std::size_t i = 0; i + 1 < l.p.size(); ++i) d = std::min(d, segment_distance(q, l.p[i], l.p[i + 1]));
    return d < site_.cfg.open_band_m + 8.0 * std::clamp(band_(q.x(), q.y()), -1.0, 1.0) && !rng_.chance(keep_);
  }

 private:
  const Site& site_;
  Rng rng_;
  ValueNoise band_;
  double keep_;
};

// Poisson-disc-like dart throwing, large trees first, off the trails.
void plant_trees(Site& site, Rng& shape_rng) {
  Rng rng(site.cfg.seed, kTreePlace);
  OpenLand open(site);
  const int n = count_on_tile(site.cfg.stems_per_ha, site.area_ha);
  std::vector<double> dbh(std::size_t(std::max(n, 0)));
  for (double& d : dbh) d = draw_dbh(rng, site.cfg);
  std::stable_sort(dbh.begin(), dbh.end(), std::greater<double>());
  for (double d : dbh)
    for (int attempt = 0; attempt < 300; ++attempt) {
      const Eigen::Vector2d q(rng.uniform(-site.half, site.half), rng.uniform(-site.half, site.half));
      if (site.tree_fits(q, base_radius(d))) {
        if (!open.thinned(q)) site.add_tree(plan_tree(shape_rng, q, d));
        break;
      }
    }
}

// --- Overhanging branches: from trees at the trail edge, reaching over the trail
// c .. c + 1.5 m above its surface, c = trail_clearance_m (the robot's height plus a margin
// in the presets: the trail is cut for it, so the robot's path is free and "traversed =
// traversable" holds). Class rule: below 1.0 m above the terrain `stem`, otherwise `canopy`.
// A missing edge tree is added.
struct Overhang {
  int tree;
  Eigen::Vector2d over;  // point over the trail the branch reaches
  double z_over;         // world height of the branch there
};

std::vector<Overhang> plan_overhangs(Site& site, Rng& shape_rng, const Heightfield& hf) {
  const WorldConfig& cfg = site.cfg;
  const double tw = site.tw, clearance = std::max(cfg.trail_clearance_m, 0.0);
  std::vector<Overhang> overhangs;
  Rng rng(cfg.seed, kOverhang);
  for (const Polyline& l : site.lines) {
    const int n = int(std::lround(std::max(cfg.overhanging_branches_per_100m, 0.0) * l.length() / 100.0));
    for (int i = 0; i < n; ++i) {
      const double s = (i + rng.uniform(0.1, 0.9)) / n * l.length();
      const Eigen::Vector2d c = l.at(s), t = l.tangent(s);
      const double side = rng.chance(0.5) ? 1.0 : -1.0;
      const Eigen::Vector2d nrm = Eigen::Vector2d(-t.y(), t.x()) * side;
      const Eigen::Vector2d want = c + nrm * (tw / 2 + 1.5);
      int best = -1;
      double best_d = 4.0;
      site.tree_grid.for_near(want, 4.0, [&](int k) {
        const double d = (site.plans[std::size_t(k)].xy - want).norm();
        if (d < best_d) best_d = d, best = k;
        return true;
      });
      if (best < 0) {
        const double d = draw_dbh(rng, cfg);
        const Eigen::Vector2d q = c + nrm * (tw / 2 + 0.5 + base_radius(d) + rng.uniform(0.3, 1.5));
        if (!site.tree_fits(q, base_radius(d))) continue;
        best = int(site.plans.size());
        site.add_tree(plan_tree(shape_rng, q, d));
      }
      const Eigen::Vector2d over = c - nrm * rng.uniform(-0.2, 0.45) * tw;
      overhangs.push_back({best, over, hf.height(c.x(), c.y()) + rng.uniform(clearance, clearance + 1.5)});
    }
  }
  return overhangs;
}

// One overhanging branch from tree t (frame g) to o.over, three cones and a few leaves.
void add_overhanging_branch(World& w, const Site& site, Rng& rng, const TreePlan& t, const TreeGeometry& g,
                            const Overhang& o) {
  const double tw = site.tw, clearance = std::max(site.cfg.trail_clearance_m, 0.0);
  auto ground = [&](double x, double y) { return w.terrain.height(x, y); };
  // Starts a little higher on the trunk (it sags towards the tip); never below 0.8 m
  // on its own tree, whose ground may be above the trail on a side slope.
  const double zs =
      std::max(std::min(o.z_over + rng.uniform(0.0, 0.4), g.base.z() + 0.5 * t.height), g.base.z() + 0.8);
  const Eigen::Vector3d p0 = g.at(zs - g.base.z(), t.height);
  Eigen::Vector3d p2(o.over.x(), o.over.y(), o.z_over);
  Eigen::Vector3d p1 = 0.5 * (p0 + p2) + Eigen::Vector3d(0, 0, rng.uniform(-0.15, 0.25));
  const double r0 = std::min(0.5 * trunk_radius(t, zs - g.base.z()), rng.uniform(0.02, 0.05));
  auto cls = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const Eigen::Vector3d m = 0.5 * (a + b);
    return m.z() - ground(m.x(), m.y()) < 1.0 ? SemanticClass::Stem : SemanticClass::Canopy;
  };
  Eigen::Vector3d out = p2 - p1;
  out.z() = 0;
  Eigen::Vector3d tip = p2 + out.normalized() * rng.uniform(0.2, 0.8);  // level: stays at the branch's height
  // Over the trail the branch keeps the clearance (the terrain beside a cut trail can be
  // higher than its surface): lift the free end until it does.
  for (int it = 0; it < 6; ++it) {
    double clear = 1e9;
    const std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, 3> segs{{{p0, p1}, {p1, p2}, {p2, tip}}};
    for (const auto& [a, b] : segs)
      for (double f = 0; f <= 1.0; f += 0.1) {
        const Eigen::Vector3d q = a + f * (b - a);
        if (site.near_trail.distance(q.head<2>()) < tw / 2) clear = std::min(clear, q.z() - ground(q.x(), q.y()));
      }
    if (clear >= clearance) break;
    const Eigen::Vector3d up(0, 0, clearance - clear + 0.02);
    p1 += up, p2 += up, tip += up;
  }
  add_cone(w.cones, p0, p1, r0, 0.6 * r0, cls(p0, p1));
  add_cone(w.cones, p1, p2, 0.6 * r0, 0.3 * r0, cls(p1, p2));
  add_cone(w.cones, p2, tip, 0.3 * r0, 0.004, cls(p2, tip));
  // A few leaves on the outer part, so it is seen and not only grazed.
  for (int k = 0; k < 18; ++k) {
    Eigen::Vector3d c =
        p1 + rng.uniform(0.3, 1.0) * (tip - p1) + Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()) * 0.12;
    c.z() = std::max(c.z(), ground(c.x(), c.y()) + clearance - 0.05);  // keep the clearance
    add_disc(w.discs, c, rng.unit_vector(), rng.uniform(0.04, 0.1), SemanticClass::Canopy);
  }
}

// --- Tree geometry: the woody parts and the overhanging branches now; returns the
// foliage clumps, filled last when the primitive budget is known.
std::vector<Clump> build_trees(World& w, const Site& site, Rng& shape_rng, const std::vector<Overhang>& overhangs) {
  std::vector<Clump> clumps;
  std::vector<TreeGeometry> frames;
  const auto off_trail = [&](const Eigen::Vector2d& q) { return site.near_trail.distance(q) >= site.tw / 2 + 0.2; };
  for (const auto& t : site.plans) {
    frames.push_back(tree_frame(t, w.terrain, shape_rng));
    build_tree(w, t, frames.back(), shape_rng, clumps, off_trail);
    w.trees.push_back({frames.back().base, t.dbh, t.height, t.crown_base});
  }
  Rng rng(site.cfg.seed, kOverhang + 100);
  for (const auto& o : overhangs)
    add_overhanging_branch(w, site, rng, site.plans[std::size_t(o.tree)], frames[std::size_t(o.tree)], o);
  return clumps;
}

// --- Shrubs: porous disc clusters on a few woody stems; at the trail edge they reach
// at most ~0.3 m into the trail.

// One shrub of height H and width W on the ground at base.
void add_shrub(World& w, Rng& rng, const Eigen::Vector3d& base, double H, double W, double leaf_scale) {
  const int stems = rng.integer(3, 6);
  for (int s = 0; s < stems; ++s) {
    const double az = rng.uniform(0, 2 * kPi), spread = rng.uniform(0.1, 0.3) * W;
    const Eigen::Vector3d top =
        base + Eigen::Vector3d(spread * std::cos(az), spread * std::sin(az), rng.uniform(0.5, 0.9) * H);
    add_cone(w.cones, base - Eigen::Vector3d(0, 0, 0.05), top, rng.uniform(0.008, 0.015), 0.003, SemanticClass::Shrub);
  }
  const int nclumps = rng.integer(4, 8);
  const int discs = std::max(3, int(std::lround(leaf_scale * (30 + 50 * W * H) / nclumps)));
  for (int c = 0; c < nclumps; ++c) {
    Eigen::Vector3d cc;
    do cc = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    while (cc.norm() > 1.0);
    cc = base + Eigen::Vector3d(0.4 * W * cc.x(), 0.4 * W * cc.y(), 0.55 * H + 0.4 * H * cc.z());
    for (int k = 0; k < discs; ++k) {
      Eigen::Vector3d p = cc + Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()) * (0.18 * W);
      p.z() = std::max(p.z(), base.z() + 0.08);
      add_disc(w.discs, p, rng.unit_vector(), rng.uniform(0.04, 0.12), SemanticClass::Shrub);
    }
  }
}

void add_shrubs(World& w, const Site& site) {
  Rng rng(site.cfg.seed, kShrub);
  const int n = count_on_tile(site.cfg.shrubs_per_ha, site.area_ha);
  // At most ~60k leaf discs per hectare (a shrub has ~117 on average).
  const double leaf_scale = n > 0 ? std::min(1.0, 60000.0 * site.area_ha / (117.0 * n)) : 1.0;
  const double half = site.half;
  for (int i = 0; i < n; ++i)
    for (int attempt = 0; attempt < 50; ++attempt) {
      const double H = rng.uniform(0.5, 2.0);
      const double W = std::clamp(H * rng.uniform(0.7, 1.3), 0.5, 2.0);
      const Eigen::Vector2d q(rng.uniform(-half, half), rng.uniform(-half, half));
      if (site.near_trail.distance(q) < site.tw / 2 + 0.3 + 0.5 * W || site.footpath(q) < 0.8 + 0.5 * W) continue;
      if (!site.clear_of_trees(q, [](double rb) { return rb + 0.3; })) continue;
      add_shrub(w, rng, Eigen::Vector3d(q.x(), q.y(), w.terrain.height(q.x(), q.y())), H, W, leaf_scale);
      break;
    }
}

// --- Grass: tufts of thin bent blades (2 cones each) around a small vertical disc. Patches come from value noise
// thresholded to cover `grass_cover` of the tile, boosted along the trail edges; a
// thin strip also grows on the trail. Dense grass only near the trails (full density
// within 15 m, falling to 35 % at 40 m, 10 % beyond): blades are the most numerous
// primitive, and the platforms only see the ground near the trails. Budget ~45k
// blades per hectare at grass_cover 0.35, proportional to the cover up to 1.6x
// (the foliage budget shrinks to match).

struct GrassCells {  // 1 m cells over the tile
  int n = 0;         // per side
  double side = 0;   // m
  std::vector<float> density;  // relative tuft density per cell (1 = dense patch)
  double total = 0;            // sum of density
};

GrassCells grass_cells(const World& w, const Site& site, const ValueNoise& patch, const ValueNoise& patch2) {
  GrassCells g;
  const int nc = g.n = std::max(1, int(std::floor(site.size)));
  const double cs = g.side = site.size / nc;
  const double tw = site.tw;
  std::vector<float> mask(std::size_t(nc) * nc), dist(std::size_t(nc) * nc);
  for (int j = 0; j < nc; ++j)
    for (int i = 0; i < nc; ++i) {
      const Eigen::Vector2d q(site.lo.x() + (i + 0.5) * cs, site.lo.y() + (j + 0.5) * cs);
      double d = site.near_trail.distance(q);
      if (d >= 12.0) d = w.trail_distance(q.x(), q.y());  // exact index only reaches 12 m
      const double edge = 1.2 * std::exp(-std::pow((d - (tw / 2 + 0.6)) / 0.8, 2));
      mask[std::size_t(j) * nc + i] = float(patch(q.x(), q.y()) + 0.5 * patch2(q.x(), q.y()) + edge);
      dist[std::size_t(j) * nc + i] = float(d);
    }
  std::vector<float> sorted = mask;
  const double cover = std::clamp(site.cfg.grass_cover, 0.0, 1.0);
  float tau = std::numeric_limits<float>::infinity();
  if (cover > 0) {
    const std::size_t k = std::min(sorted.size() - 1, std::size_t((1.0 - cover) * double(sorted.size())));
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(k), sorted.end());
    tau = sorted[k];
  }
  g.density.assign(mask.size(), 0.f);
  for (std::size_t k = 0; k < mask.size(); ++k) {
    const double d = dist[k];
    double rho = 0;
    if (d < tw / 2 - 0.2) {
      rho = cover > 0 ? (d < 0.35 ? 0.25 : 0.02) : 0.0;  // centre strip between the wheel tracks
    } else if (mask[k] > tau) {
      const double full = site.cfg.grass_full_m, fade = full + 25.0;
      const double zone = d < std::max(fade, 40.0) ? 1.0 - 0.65 * smoothstep(full, fade, d) : 0.1;
      rho = std::clamp((mask[k] - tau) / 0.3, 0.5, 1.0) * zone;
    }
    g.density[k] = float(rho);
    g.total += rho;
  }
  return g;
}

// One tuft of blade height th on the ground at base: the dense lower part as a small
// vertical disc, 3-8 blades of two cones each.
void add_grass_tuft(World& w, Rng& rng, const Eigen::Vector3d& base, double th) {
  const double dz = rng.uniform(0.2, 0.35) * th, daz = rng.uniform(0, kPi);
  add_disc(w.discs, base + Eigen::Vector3d(0, 0, 0.02 + dz), Eigen::Vector3d(std::cos(daz), std::sin(daz), 0.0),
           std::min(0.06, dz), SemanticClass::Grass);
  const int blades = rng.integer(3, 8);
  for (int b = 0; b < blades; ++b) {
    const double az = rng.uniform(0, 2 * kPi), tilt = rng.uniform(5, 25) * kDeg;
    const double bend = tilt + rng.uniform(10, 35) * kDeg, len = th * rng.uniform(0.6, 1.0);
    const Eigen::Vector3d h(std::cos(az), std::sin(az), 0);
    const Eigen::Vector3d p0 = base + rng.uniform(0.0, 0.05) * h;
    const Eigen::Vector3d p1 = p0 + 0.55 * len * (std::sin(tilt) * h + std::cos(tilt) * Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d p2 = p1 + 0.45 * len * (std::sin(bend) * h + std::cos(bend) * Eigen::Vector3d::UnitZ());
    const double r = rng.uniform(0.003, 0.005);
    add_cone(w.cones, p0, p1, r, 0.7 * r, SemanticClass::Grass);
    add_cone(w.cones, p1, p2, 0.7 * r, 0.3 * r, SemanticClass::Grass);
  }
}

void add_grass(World& w, const Site& site) {
  Rng rng(site.cfg.seed, kGrass);
  const double half = site.half, size = site.size;
  ValueNoise patch(rng, -half - 10, size + 20, 7.0), patch2(rng, -half - 10, size + 20, 2.5);
  ValueNoise tall(rng, -half - 10, size + 20, 10.0);
  const GrassCells cells = grass_cells(w, site, patch, patch2);
  const int nc = cells.n;
  const double cs = cells.side;
  const double cover = std::clamp(site.cfg.grass_cover, 0.0, 1.0);
  const double blades_per_tuft = 5.5;
  const double density = std::max(site.cfg.grass_density, 0.0);
  const double max_tufts_per_m2 = 6.0 * density;
  const double blade_budget = 45000.0 * site.area_ha * std::min(cover / 0.35, 1.6) * density;
  const double tufts_per_m2 =
      cells.total > 0 ? std::min(max_tufts_per_m2, blade_budget / (blades_per_tuft * cells.total * cs * cs)) : 0.0;
  for (int j = 0; j < nc; ++j)
    for (int i = 0; i < nc; ++i) {
      const std::size_t k = std::size_t(j) * nc + i;
      if (cells.density[k] <= 0) continue;
      const int tufts = rng.poisson(cells.density[k] * tufts_per_m2 * cs * cs);
      for (int t = 0; t < tufts; ++t) {
        const Eigen::Vector2d q(site.lo.x() + (i + rng.uniform()) * cs, site.lo.y() + (j + rng.uniform()) * cs);
        const bool on = site.near_trail.distance(q) < site.tw / 2 - 0.2;
        const double H = site.cfg.grass_height_m;  // the defaults give 0.5 + 0.15 t + 0.08 n in [0.2, 0.8]
        const double th = on ? rng.uniform(0.08, 0.25)
                             : std::clamp(H + (0.3 * H) * tall(q.x(), q.y()) + (0.16 * H) * rng.normal(), 0.4 * H, 1.6 * H);
        add_grass_tuft(w, rng, Eigen::Vector3d(q.x(), q.y(), w.terrain.height(q.x(), q.y()) - 0.02), th);
      }
    }
}

// --- Rocks: perturbed, flattened icospheres 0.2-1.2 m, sunk 20-50 % into the ground, off the trail.

struct RockTemplate {  // the unit icosphere and each vertex's neighbours
  std::vector<Eigen::Vector3d> unit;
  std::vector<Eigen::Vector3i> faces;
  std::vector<std::vector<int>> nbr;
};

RockTemplate rock_template() {
  RockTemplate t;
  icosphere(t.unit, t.faces, 2);
  t.nbr.resize(t.unit.size());
  for (const auto& f : t.faces)
    for (int e = 0; e < 3; ++e) t.nbr[std::size_t(f[e])].push_back(f[(e + 1) % 3]);
  return t;
}

// A rock with semi-axes a, b, c at q: smooth random bumps (per-vertex noise averaged over
// neighbours twice), a random yaw, sunk 20-50 % into the ground at ground_z.
Mesh rock_mesh(Rng& rng, const RockTemplate& ico, const Eigen::Vector2d& q, double a, double b, double c,
               double ground_z) {
  std::vector<double> bump(ico.unit.size());
  for (double& v : bump) v = rng.uniform(-1, 1);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<double> nb(bump.size());
    for (std::size_t v = 0; v < bump.size(); ++v) {
      double s = bump[v];
      for (int u : ico.nbr[v]) s += bump[std::size_t(u)];
      nb[v] = s / double(ico.nbr[v].size() + 1);
    }
    bump = std::move(nb);
  }
  const double yaw = rng.uniform(0, 2 * kPi), sink = rng.uniform(0.2, 0.5);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d centre(q.x(), q.y(), ground_z + c * (1.0 - 2.0 * sink));
  Mesh m;
  m.label = id(SemanticClass::Rock);
  for (std::size_t v = 0; v < ico.unit.size(); ++v) {
    const Eigen::Vector3d p = ico.unit[v].cwiseProduct(Eigen::Vector3d(a, b, c)) * (1.0 + 0.35 * bump[v]);
    m.vertices.push_back(f3(centre + R * p));
  }
  m.triangles = ico.faces;
  return m;
}

void add_rocks(World& w, const Site& site) {
  Rng rng(site.cfg.seed, kRock);
  const RockTemplate ico = rock_template();
  const int n = count_on_tile(site.cfg.rocks_per_ha, site.area_ha);
  const double half = site.half;
  for (int i = 0; i < n; ++i)
    for (int attempt = 0; attempt < 50; ++attempt) {
      const double D = 0.2 + 1.0 * std::pow(rng.uniform(), 1.5);
      const double a = D / 2, b = a * rng.uniform(0.6, 1.0), c = a * rng.uniform(0.4, 0.8);
      const Eigen::Vector2d q(rng.uniform(-half, half), rng.uniform(-half, half));
      if (site.near_trail.distance(q) < site.tw / 2 + 0.3 + a || site.footpath(q) < 0.8 + a) continue;
      if (!site.clear_of_trees(q, [&](double rb) { return rb + a + 0.1; })) continue;
      w.meshes.push_back(rock_mesh(rng, ico, q, a, b, c, w.terrain.height(q.x(), q.y())));
      break;
    }
}

// Small stones (spheres, 4-12 cm, half sunk), three for each rock, off the trail.
void add_stones(World& w, const Site& site) {
  Rng srng(site.cfg.seed, kStone);
  const int n = 3 * count_on_tile(site.cfg.rocks_per_ha, site.area_ha);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d q(srng.uniform(-site.half, site.half), srng.uniform(-site.half, site.half));
    const double r = srng.uniform(0.04, 0.12);
    if (site.near_trail.distance(q) < site.tw / 2 + 0.2) continue;
    Sphere s;
    s.center = f3(Eigen::Vector3d(q.x(), q.y(), w.terrain.height(q.x(), q.y()) - 0.3 * r));
    s.radius = float(r);
    s.label = id(SemanticClass::Rock);
    w.spheres.push_back(s);
  }
}

// --- Deadwood: fallen logs, horizontal tapered cones 2-10 m resting on (partly in) the terrain.

// A log of radius r along the joints pts (~1 m apart) on the ground, raised where the
// ground between two joints bulges above their chord; the centre line embed (50-90 %)
// of a radius above that (the log is partly sunk, never buried), tapering by a quarter.
void lay_log(World& w, const std::vector<Eigen::Vector2d>& pts, double r, double embed) {
  auto ground = [&](double x, double y) { return w.terrain.height(x, y); };
  const int segs = int(pts.size()) - 1;
  std::vector<double> g0(pts.size()), rest(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) rest[k] = g0[k] = ground(pts[k].x(), pts[k].y());
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    double bulge = 0;
    for (double f : {0.25, 0.5, 0.75}) {
      const Eigen::Vector2d q = pts[k] + f * (pts[k + 1] - pts[k]);
      bulge = std::max(bulge, ground(q.x(), q.y()) - ((1 - f) * g0[k] + f * g0[k + 1]));
    }
    rest[k] = std::max(rest[k], g0[k] + bulge);
    rest[k + 1] = std::max(rest[k + 1], g0[k + 1] + bulge);
  }
  for (int k = 0; k < segs; ++k) {
    const double ra = r * (1.0 - 0.25 * k / segs), rb = r * (1.0 - 0.25 * (k + 1) / segs);
    const Eigen::Vector3d a(pts[k].x(), pts[k].y(), rest[std::size_t(k)] + embed * ra);
    const Eigen::Vector3d b(pts[k + 1].x(), pts[k + 1].y(), rest[std::size_t(k) + 1] + embed * rb);
    add_cone(w.cones, a, b, ra, rb, SemanticClass::Deadwood);
  }
}

void add_deadwood(World& w, const Site& site) {
  Rng rng(site.cfg.seed, kDeadwood);
  const int n = count_on_tile(site.cfg.deadwood_per_ha, site.area_ha);
  const double half = site.half;
  for (int i = 0; i < n; ++i)
    for (int attempt = 0; attempt < 50; ++attempt) {
      const double len = 2.0 + 8.0 * std::pow(rng.uniform(), 1.5);
      const double r = std::min(0.08 + 0.22 * std::pow(rng.uniform(), 1.5), 0.03 * len + 0.08);
      const double az = rng.uniform(0, 2 * kPi);
      const Eigen::Vector2d c(rng.uniform(-half, half), rng.uniform(-half, half)), dir(std::cos(az), std::sin(az));
      const int segs = std::max(1, int(std::ceil(len / 1.0)));
      std::vector<Eigen::Vector2d> pts;
      bool ok = true;
      for (int k = 0; k <= segs && ok; ++k) {
        const Eigen::Vector2d q = c + dir * (len * (double(k) / segs - 0.5));
        ok = site.inside(q, 0.0) && site.near_trail.distance(q) >= site.tw / 2 + 0.3 + r &&
             site.footpath(q) >= 0.8 + r && site.clear_of_trees(q, [&](double rb) { return rb + r + 0.1; });
        pts.push_back(q);
      }
      if (!ok) continue;
      lay_log(w, pts, r, rng.uniform(0.5, 0.9));
      break;
    }
}

// --- Tree foliage with what is left of the primitive budget: ~575k primitives per
// hectare in all (2.3 M on the default 4 ha tile; the Embree build stays ~1 s),
// foliage between 100k and 300k discs per hectare. Dense stands get sparser crowns.
void add_foliage(World& w, const Site& site, const std::vector<Clump>& clumps) {
  const Heightfield& hf = w.terrain;
  const double area_ha = site.area_ha;
  std::size_t others = w.cones.size() + w.discs.size() + w.spheres.size() + 2 * std::size_t(hf.nx - 1) * (hf.ny - 1);
  for (const auto& m : w.meshes) others += m.triangles.size();
  const double budget = std::clamp(575000.0 * area_ha - double(others), 100000.0 * area_ha, 300000.0 * area_ha);
  double wanted = 0;
  for (const auto& c : clumps) wanted += discs_wanted(c);
  const double scale = wanted > budget ? budget / wanted : 1.0;
  Rng rng(site.cfg.seed, kLeaves);
  for (const auto& c : clumps)
    leaf_clump(w, rng, c.centre, c.radius, std::max(3, int(std::lround(discs_wanted(c) * scale))), c.conifer);
}

}  // namespace

// ---------------------------------------------------------------------------

World generate_world(const WorldConfig& cfg) {
  if (!(cfg.size_m > 0) || !(cfg.terrain_cell_m > 0) || cfg.size_m / cfg.terrain_cell_m > 20000)
    throw Error("world size and terrain cell must be positive (size_m " + std::to_string(cfg.size_m) +
                    ", terrain_cell_m " + std::to_string(cfg.terrain_cell_m) + ")",
                "world");
  if (cfg.dbh_min_m <= 0 || cfg.dbh_max_m < cfg.dbh_min_m)
    throw Error("dbh range must satisfy 0 < dbh_min_m <= dbh_max_m", "world");

  World w;
  w.config = cfg;
  Site site(cfg);
  lay_trails(w, site);
  shape_terrain(w, site);
  if (cfg.walking_person) add_person(w, site);
  Rng shape_rng(cfg.seed, kTreeShape);
  plant_trees(site, shape_rng);
  const std::vector<Overhang> overhangs = plan_overhangs(site, shape_rng, w.terrain);
  const std::vector<Clump> clumps = build_trees(w, site, shape_rng, overhangs);
  add_shrubs(w, site);
  add_grass(w, site);
  add_rocks(w, site);
  add_stones(w, site);
  add_deadwood(w, site);
  add_foliage(w, site, clumps);
  return w;
}

}  // namespace sylva::sim
