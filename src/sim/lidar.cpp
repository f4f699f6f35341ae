#include "sylva/sim/lidar.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "sylva/core/classes.hpp"
#include "sylva/core/error.hpp"
#include "sylva/sim/random.hpp"

// Conventions shared by all models:
// - Sensor frame: x forward, y left, z up. Ring 0 is the lowest beam for every
//   model (Velodyne's ROS "ring" does this; Ouster and Hesai number channel 0 as
//   the top beam, so their rings are reversed here).
// - Spinning sensors rotate clockwise seen from above, as the VLP-16, OS1 and
//   XT32 do. Column c fires at azimuth pi - 2 pi c / columns (counter-clockwise
//   from +x): column 0 looks backwards, so the sweep's seam is behind the robot,
//   which is also where Ouster's column 0 lies (its encoder angle 2 pi (1 - c / W)
//   in the lidar frame, which is the sensor frame turned by pi about z).
// - All rings of a column fire at t_start + c / (columns * rate_hz) along the same
//   azimuth (the VLP-16's 2.3 us per-laser stagger and Ouster's per-beam azimuth
//   offsets are left out: sub-millimetre at robot speeds).

namespace sylva::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// Mixed returns: an edge is a range jump of more than this inside the beam's
// footprint; such a beam returns an in-between range with this probability.
constexpr double kMixedEdgeGap = 0.3;
constexpr double kMixedProbability = 0.5;

// Non-repetitive (Livox Mid-360) stand-in pattern, the real one being proprietary:
// one emitter line per elevation_deg entry, stacked, each nodding in a triangle wave
// through its own band (centre +- half the spacing) while a 10 Hz rotor turns them
// all; they fire together. The nod rate is not a multiple of the frame rate
// (fraction = golden ratio), so each frame's zig-zag is shifted against the last and
// successive frames fill each other's gaps. ~175 nods per turn make the zig-zag's
// line spacing about equal to its point spacing for 5,000 firings in a 14.75 deg band.
constexpr double kLivoxRotorHz = 10.0;
constexpr double kLivoxNodHz = 10.0 * (174.0 + 0.6180339887498949);
constexpr int kLivoxFiringsPerBlock = 50;  // firings sharing one generator

std::vector<double> linspace(double lo, double hi, int n) {
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i) v[i] = lo + (hi - lo) * i / (n - 1);
  return v;
}


// Diffuse reflectivity at 905 nm per SemanticClass (bark and soil are dark, leaves bright).
double reflectivity(std::uint16_t label) {
  static constexpr double kRho[kNumClasses] = {0.3, 0.25, 0.45, 0.4, 0.3, 0.5, 0.3, 0.25, 0.6, 0.0};
  return label < kNumClasses ? kRho[label] : 0.3;
}

struct Firing {  // one column (or Livox firing): time and the sensor pose then
  double t_rel = 0.0;
  Eigen::Matrix3d R;
  Eigen::Vector3d o;
};

struct Return {
  Eigen::Vector3d p;
  float intensity = 0.f;
  std::uint16_t label = 0;
  bool valid = false;
};

struct Beam {  // per-sweep constants of the ray caster
  const Scene& scene;
  const LidarModel& m;
  double cos_half, sin_half;  // half the divergence, for the edge ray
  bool mixed;
  const SelfBody* body;  // may be null
};

// Nearest entry of the sensor-frame ray along unit d into a body box (slab test in the base frame),
// infinity when it misses every box. A ray starting inside a box hits it at range 0.
double body_range(const SelfBody& b, const Eigen::Vector3d& d) {
  const Eigen::Vector3d o = b.T_base_lidar.translation(), v = b.T_base_lidar.rotation() * d;
  double best = std::numeric_limits<double>::infinity();
  for (const BodyBox& box : b.boxes) {
    double t0 = 0, t1 = best;
    for (int a = 0; a < 3 && t0 <= t1; ++a) {
      if (std::abs(v[a]) < 1e-12) {
        if (o[a] < box.lo[a] || o[a] > box.hi[a]) t0 = 1, t1 = 0;
        continue;
      }
      double ta = (box.lo[a] - o[a]) / v[a], tb = (box.hi[a] - o[a]) / v[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    }
    if (t0 <= t1) best = t0;
  }
  return best;
}

// A return from the robot's own body at range r (normal: the box face is not tracked; a diffuse
// 0.7 incidence factor stands in for it).
bool body_return(const Beam& b, const Eigen::Vector3d& d, double r, Rng& rng, Return& out) {
  if (r < b.m.min_range) return false;  // blocked, no echo
  if (b.m.dropout > 0 && rng.uniform() < b.m.dropout) return false;
  const double range = r + b.m.range_noise_std * rng.normal();
  if (range < b.m.min_range) return false;
  const double refl = b.body->reflectivity * 0.7;
  out.p = range * d;
  out.intensity = float(std::round(255.0 * std::min(1.0, refl)));
  out.label = 0;
  out.valid = true;
  return true;
}

// One beam along sensor-frame direction d; false for a no-return.
bool cast_beam(const Beam& b, const Firing& f, const Eigen::Vector3d& d, Rng& rng, Return& out) {
  const Eigen::Vector3d dw = f.R * d;
  const Hit h = b.scene.intersect(f.o, dw, b.m.max_range);
  if (b.body) {
    const double rb = body_range(*b.body, d);
    if (rb < b.m.max_range && (!h.hit || rb < h.range)) return body_return(b, d, rb, rng, out);
  }
  // Something closer than min_range still blocks the beam: no return, not see-through.
  if (!h.hit || h.range < b.m.min_range) return false;
  if (b.m.dropout > 0 && rng.uniform() < b.m.dropout) return false;
  double range = h.range;
  std::uint16_t label = h.label;
  double refl = reflectivity(h.label) * std::abs(h.normal.dot(dw));
  if (b.mixed) {
    // One extra ray at the footprint's edge, left or right: a range jump inside the
    // footprint (leaf edge, stem silhouette) makes the sensor average the echoes.
    const double s = rng.coin() ? 1.0 : -1.0;
    const Eigen::Vector3d de(d.x() * b.cos_half - s * d.y() * b.sin_half,
                             s * d.x() * b.sin_half + d.y() * b.cos_half, d.z());
    const Eigen::Vector3d dwe = f.R * de;
    const Hit e = b.scene.intersect(f.o, dwe, b.m.max_range);
    if (e.hit && std::abs(e.range - h.range) > kMixedEdgeGap && rng.uniform() < kMixedProbability) {
      const bool edge_nearer = e.range < h.range;
      const double near = edge_nearer ? e.range : h.range, far = edge_nearer ? h.range : e.range;
      range = near + rng.uniform() * (far - near);
      label = edge_nearer ? e.label : h.label;
      refl = 0.5 * (refl + reflectivity(e.label) * std::abs(e.normal.dot(dwe)));
    }
  }
  if (b.m.range_noise_std > 0) range += b.m.range_noise_std * rng.normal();
  if (range < b.m.min_range || range > b.m.max_range) return false;
  // Weak echoes (dark bark, grazing ground) fall below the detection threshold earlier.
  if (b.m.range_by_reflectivity && range > b.m.max_range * std::sqrt(std::max(refl, 0.0) / 0.8)) return false;
  out.p = range * d;
  // Intensity like Ouster's calibrated "reflectivity": the raw echo ~ rho cos(i) / r^2
  // is multiplied back by r^2, leaving rho |cos(i)|, scaled so that a 100 % Lambertian
  // target at normal incidence reads 255.
  out.intensity = float(std::round(255.0 * std::min(1.0, refl)));
  out.label = label;
  out.valid = true;
  return true;
}

// Non-repetitive pattern: direction of emitter line k of n at absolute time t, its
// band centred on el_mid with height band (counter-clockwise azimuth; the Mid-360's
// rotation sense is not documented).
Eigen::Vector3d livox_direction(double t, int k, int n, double el_mid, double band) {
  // Emitters are spread around the turn and in nod phase, so they do not fire in step.
  const double az_cycles = kLivoxRotorHz * t + double(k) / n;
  const double nod = kLivoxNodHz * t + 0.5 * k / n;
  const double az = 2.0 * kPi * (az_cycles - std::floor(az_cycles));
  const double tri = 1.0 - std::abs(2.0 * (nod - std::floor(nod)) - 1.0);  // 0..1..0
  const double el = (el_mid + band * (tri - 0.5)) * kDeg;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

}  // namespace

std::vector<std::string> lidar_model_names() { return {"vlp16", "os1-64", "os1-64-2048", "os1-128", "xt32", "mid360"}; }

LidarModel lidar_model(const std::string& name) {
  LidarModel m;
  m.name = name;
  if (name == "vlp16") {
    // Velodyne VLP-16 datasheet/manual: 16 lasers at -15..+15 deg every 2 deg
    // (fired interleaved -15, +1, -13, +3, ...; rings sorted by elevation here),
    // 0.2 deg azimuth steps at 10 Hz = 1800 columns, 100 m range, +-3 cm accuracy,
    // beam divergence 3.0 mrad horizontal. Minimum range 0.5 m (driver default-ish).
    m.elevation_deg = linspace(-15.0, 15.0, 16);
    m.columns = 1800;
    m.min_range = 0.5, m.max_range = 100.0;
    m.range_noise_std = 0.03;
    m.beam_divergence_rad = 0.003;
  } else if (name == "os1-64" || name == "os1-64-2048") {
    // Ouster OS1-64 (gen 1 / rev C): 33.2 deg vertical FOV, beams ~0.53 deg apart
    // (design beam_altitude_angles +16.6..-16.6; here exactly uniform), 1024 x 10 Hz (or the
    // 2048 x 10 mode RELLIS-3D recorded in), 0.3-120 m, precision a few cm (0.03 m 1 sigma),
    // beam divergence 0.18 deg FWHM.
    m.elevation_deg = linspace(-16.6, 16.6, 64);
    m.columns = name == "os1-64" ? 1024 : 2048;
    m.min_range = 0.3, m.max_range = 120.0;
    m.range_noise_std = 0.03;
    m.beam_divergence_rad = 0.18 * kDeg;
  } else if (name == "os1-128") {
    // Ouster OS1-128: 45 deg vertical FOV (+-22.5, uniform), 1024 x 10 Hz, as OS1-64 otherwise.
    m.elevation_deg = linspace(-22.5, 22.5, 128);
    m.columns = 1024;
    m.min_range = 0.3, m.max_range = 120.0;
    m.range_noise_std = 0.03;
    m.beam_divergence_rad = 0.18 * kDeg;
  } else if (name == "xt32") {
    // Hesai PandarXT-32 datasheet: 32 channels -16..+15 deg at 1 deg, 0.18 deg azimuth
    // at 10 Hz = 2000 columns, 0.05-120 m, accuracy +-1 cm, precision 0.5 cm (1 sigma,
    // 0.01 m used). Divergence not in the datasheet summary: 2 mrad assumed.
    m.elevation_deg = linspace(-16.0, 15.0, 32);
    m.columns = 2000;
    m.min_range = 0.05, m.max_range = 120.0;
    m.range_noise_std = 0.01;
    m.beam_divergence_rad = 0.002;
  } else if (name == "mid360") {
    // Livox Mid-360 manual: FOV 360 x 59 deg (-7..+52), 200,000 points/s, 10 Hz frames
    // -> 20,000 points per frame, blind zone 0.1 m, 40 m at 10 % reflectivity (70 m at
    // 80 %; 40 used), range precision <= 2 cm (1 sigma at 10 m). Its points carry a
    // "line" 0..3 (4 emitters), used as ring. elevation_deg holds the centres of the
    // 4 stacked 14.75 deg bands the lines scan (-7 + 14.75 (k + 1/2)), so the FOV is
    // the centres +- half a spacing; columns = firings of all 4 lines per frame.
    m.elevation_deg = linspace(-7.0 + 0.5 * 14.75, 52.0 - 0.5 * 14.75, 4);
    m.non_repetitive = true;
    m.points_per_scan = 20000;
    m.columns = m.points_per_scan / 4;
    m.min_range = 0.1, m.max_range = 40.0;
    m.range_noise_std = 0.02;
    m.beam_divergence_rad = 0.0025;  // not published; Ouster-like assumed
  } else {
    std::string known;
    for (const auto& n : lidar_model_names()) known += (known.empty() ? "" : ", ") + n;
    throw Error("unknown lidar model '" + name + "' (known: " + known + ")", "lidar model");
  }
  return m;
}

PointCloud simulate_scan(const Scene& scene, const LidarModel& model,
                         const std::function<SE3(double)>& sensor_pose, double t_start, std::uint64_t seed,
                         const SelfBody* body) {
  if (model.rate_hz <= 0) throw Error("lidar rate_hz must be positive", model.name);
  if (model.min_range < 0 || model.max_range <= model.min_range)
    throw Error("lidar needs 0 <= min_range < max_range", model.name);
  const bool livox = model.non_repetitive;
  const int rings = int(model.elevation_deg.size());
  if (livox && (rings < 2 || model.points_per_scan < rings))
    throw Error("non-repetitive lidar needs >= 2 emitter lines and points_per_scan >= lines", model.name);
  if (!livox && (rings == 0 || model.columns <= 0)) throw Error("spinning lidar needs rings and columns", model.name);
  const int firings = livox ? model.points_per_scan / rings : model.columns;
  const double firing_dt = 1.0 / (firings * model.rate_hz);

  // Poses once per firing, in order, here: sensor_pose need not be thread-safe.
  std::vector<Firing> fire(firings);
  for (int c = 0; c < firings; ++c) {
    fire[c].t_rel = c * firing_dt;
    const SE3 T = sensor_pose(t_start + fire[c].t_rel);
    fire[c].R = T.rotation();
    fire[c].o = T.translation();
  }
  std::vector<double> cos_el(rings), sin_el(rings);
  for (int r = 0; r < rings; ++r) {
    cos_el[r] = std::cos(model.elevation_deg[r] * kDeg);
    sin_el[r] = std::sin(model.elevation_deg[r] * kDeg);
  }
  const double band = livox ? (model.elevation_deg.back() - model.elevation_deg.front()) / (rings - 1) : 0.0;

  const Beam beam{scene, model, std::cos(0.5 * model.beam_divergence_rad), std::sin(0.5 * model.beam_divergence_rad),
                  model.beam_divergence_rad > 0, body && !body->boxes.empty() ? body : nullptr};
  // The generators depend on (seed, t_start, block) only: no thread-count dependence,
  // and a fixed seed still gives fresh noise in every sweep.
  const std::uint64_t sweep_key = splitmix64(seed ^ splitmix64(std::bit_cast<std::uint64_t>(t_start)));
  const int per_block = livox ? kLivoxFiringsPerBlock : 1;
  const int blocks = (firings + per_block - 1) / per_block;
  std::vector<Return> out(std::size_t(firings) * rings);

  tbb::parallel_for(tbb::blocked_range<int>(0, blocks), [&](const tbb::blocked_range<int>& range) {
    for (int blk = range.begin(); blk != range.end(); ++blk) {
      Rng rng(splitmix64(sweep_key + std::uint64_t(blk)));
      const int c_end = std::min(firings, (blk + 1) * per_block);
      for (int c = blk * per_block; c < c_end; ++c) {
        const Firing& f = fire[c];
        Return* col = &out[std::size_t(c) * rings];
        if (livox) {
          const double t = t_start + f.t_rel;
          for (int k = 0; k < rings; ++k)
            cast_beam(beam, f, livox_direction(t, k, rings, model.elevation_deg[k], band), rng, col[k]);
        } else {
          const double az = kPi - 2.0 * kPi * c / firings;
          const double ca = std::cos(az), sa = std::sin(az);
          for (int r = 0; r < rings; ++r)
            cast_beam(beam, f, Eigen::Vector3d(cos_el[r] * ca, cos_el[r] * sa, sin_el[r]), rng, col[r]);
        }
      }
    }
  });

  // Merge in column order, rings within a column.
  std::size_t n = 0;
  for (const Return& r : out) n += r.valid;
  PointCloud cloud;
  cloud.stamp = t_start;
  cloud.xyz.reserve(n), cloud.intensity.reserve(n), cloud.time.reserve(n);
  cloud.ring.reserve(n), cloud.label.reserve(n);
  for (int c = 0; c < firings; ++c)
    for (int r = 0; r < rings; ++r) {
      const Return& p = out[std::size_t(c) * rings + r];
      if (!p.valid) continue;
      cloud.xyz.push_back(p.p);
      cloud.intensity.push_back(p.intensity);
      cloud.time.push_back(float(fire[c].t_rel));
      cloud.ring.push_back(std::uint16_t(r));
      cloud.label.push_back(p.label);
    }
  return cloud;
}

}  // namespace sylva::sim
