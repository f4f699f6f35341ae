// Image-LiDAR semantic fusion, Overcoming Nature §IV-A.
#include <algorithm>
#include <cmath>
#include <limits>

#include "sylva/core/classes.hpp"
#include "sylva/core/error.hpp"
#include "sylva/fusion/fusion.hpp"

namespace sylva::fusion {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Candidate {
  std::uint32_t point;
  std::int32_t u, v;  // pixel
  float uf, vf;       // sub-pixel projection
  float range;        // from the camera centre, m
};

// tan of the half field of view: the configured angle, else what the image covers (the wider
// side of the principal point, so that no pixel is lost; the bounds check does the rest).
double tan_half_fov(double half_deg, double fx, double c, int size) {
  if (half_deg > 0.0) return std::tan(std::min(half_deg, 89.9) * kDeg);
  return std::max(c + 0.5, double(size) - 0.5 - c) / fx;
}

// §IV-A: p_cam = T p_lidar, the angle test, projection; the points that land on the image.
std::vector<Candidate> candidates(const PointCloud& scan, const CameraView& view, const FusionConfig& cfg) {
  const CameraModel& cam = view.camera;
  // |atan2(x, z)| <= half fov  <=>  |x| <= z tan(half fov) for z > 0.
  const double th = tan_half_fov(cfg.half_fov_horizontal_deg, cam.fx, cam.cx, cam.width);
  const double tv = tan_half_fov(cfg.half_fov_vertical_deg, cam.fy, cam.cy, cam.height);
  const Eigen::Matrix3d R = view.T_camera_lidar.rotation();
  const Eigen::Vector3d t = view.T_camera_lidar.translation();
  const double max_r2 = cfg.max_range * cfg.max_range;
  std::vector<Candidate> out;
  out.reserve(scan.size() / 3);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (scan.xyz[i].squaredNorm() < 1e-12) continue;  // a no-return stored as zeros (KITTI .bin of an Ouster)
    const Eigen::Vector3d p = R * scan.xyz[i] + t;
    const double z = p.z();
    if (!(z >= cfg.min_depth) || std::abs(p.x()) > z * th || std::abs(p.y()) > z * tv) continue;
    const double r2 = p.squaredNorm();
    if (r2 > max_r2) continue;
    const auto uv = project(cam, p);
    if (!uv) continue;
    const double uf = std::floor(uv->x() + 0.5), vf = std::floor(uv->y() + 0.5);  // pixel u covers [u - 0.5, u + 0.5)
    if (!(uf >= 0.0 && uf < cam.width && vf >= 0.0 && vf < cam.height)) continue;
    out.push_back({std::uint32_t(i), std::int32_t(uf), std::int32_t(vf), float(uv->x()), float(uv->y()),
                   float(std::sqrt(r2))});
  }
  return out;
}

// Occlusion (§IV-A leaves it implicit; without it a point behind a trunk takes the trunk's class):
// each point covers a rectangle of its share of the scan pattern; the nearest cover per pixel is
// what the camera sees there.
std::vector<bool> visible(const std::vector<Candidate>& cs, const CameraModel& cam, const FusionConfig& cfg) {
  std::vector<bool> vis(cs.size(), true);
  if (!cfg.occlusion || cs.empty()) return vis;
  const int hx = std::max(0, int(std::lround(cam.fx * std::tan(0.5 * cfg.cover_horizontal_deg * kDeg))));
  const int hy = std::max(0, int(std::lround(cam.fy * std::tan(0.5 * cfg.cover_vertical_deg * kDeg))));
  // The buffer spans only the rows and columns the points reach.
  int u0 = cam.width, u1 = -1, v0 = cam.height, v1 = -1;
  for (const Candidate& c : cs) u0 = std::min(u0, c.u), u1 = std::max(u1, c.u), v0 = std::min(v0, c.v), v1 = std::max(v1, c.v);
  u0 = std::max(0, u0 - hx), u1 = std::min(cam.width - 1, u1 + hx);
  v0 = std::max(0, v0 - hy), v1 = std::min(cam.height - 1, v1 + hy);
  const int w = u1 - u0 + 1, h = v1 - v0 + 1;
  std::vector<float> zbuf(std::size_t(w) * h, std::numeric_limits<float>::infinity());
  for (const Candidate& c : cs) {
    const int a = std::max(c.u - hx, u0) - u0, b = std::min(c.u + hx, u1) - u0;
    for (int v = std::max(c.v - hy, v0); v <= std::min(c.v + hy, v1); ++v) {
      float* row = zbuf.data() + std::size_t(v - v0) * w;
      for (int u = a; u <= b; ++u) row[u] = std::min(row[u], c.range);
    }
  }
  const float rel = float(1.0 + cfg.occlusion_tolerance_rel), abs_tol = float(cfg.occlusion_tolerance_m);
  for (std::size_t k = 0; k < cs.size(); ++k) {
    const float nearest = zbuf[std::size_t(cs[k].v - v0) * w + (cs[k].u - u0)];
    vis[k] = cs[k].range <= nearest * rel + abs_tol;
  }
  return vis;
}

// The class under the beam's footprint (a disc of radius rho px around the projection): the
// pixel's class when every pixel the disc touches has it, else 0 (a return that straddles a
// class border, e.g. a grass blade or a stem edge, has no single class).
std::uint8_t footprint_class(const Segmentation& seg, const Candidate& c, double rho) {
  const std::uint8_t label = seg.label_at(c.u, c.v);
  if (rho <= 0.0) return label;
  const int u0 = std::max(0, int(std::floor(c.uf - rho + 0.5))), u1 = std::min(seg.width - 1, int(std::floor(c.uf + rho + 0.5)));
  const int v0 = std::max(0, int(std::floor(c.vf - rho + 0.5))), v1 = std::min(seg.height - 1, int(std::floor(c.vf + rho + 0.5)));
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const double dx = std::max(std::abs(c.uf - u) - 0.5, 0.0), dy = std::max(std::abs(c.vf - v) - 0.5, 0.0);
      if (dx * dx + dy * dy <= rho * rho && seg.label_at(u, v) != label) return 0;
    }
  return label;
}

}  // namespace

PointCloud fuse(const PointCloud& scan, std::span<const CameraView> cameras, const FusionConfig& cfg,
                FusionStats* stats) {
  scan.check_consistent("fusion input");
  PointCloud out = scan;
  out.label.assign(scan.size(), 0);
  std::vector<double>& conf = out.add_extra("confidence").values;
  std::fill(conf.begin(), conf.end(), 0.0);
  std::vector<std::uint8_t> seen(scan.size(), 0);  // 1 in fov, 2 visible
  for (const CameraView& view : cameras) {
    check_camera(view.camera);
    if (!view.segmentation) throw Error("fusion: a camera has no segmentation");
    const Segmentation& seg = *view.segmentation;
    if (seg.width != view.camera.width || seg.height != view.camera.height ||
        seg.label.size() != std::size_t(seg.width) * seg.height || seg.confidence.size() != seg.label.size())
      throw Error("segmentation is " + std::to_string(seg.width) + "x" + std::to_string(seg.height) +
                  ", the camera " + std::to_string(view.camera.width) + "x" + std::to_string(view.camera.height));
    const std::vector<Candidate> cs = candidates(scan, view, cfg);
    const std::vector<bool> vis = visible(cs, view.camera, cfg);
    const double rho = view.camera.fx * std::tan(0.5 * cfg.footprint_deg * kDeg);
    for (std::size_t k = 0; k < cs.size(); ++k) {
      const std::uint32_t i = cs[k].point;
      seen[i] = std::max<std::uint8_t>(seen[i], vis[k] ? 2 : 1);
      if (!vis[k]) continue;
      const std::uint8_t label = footprint_class(seg, cs[k], rho);
      const float c = seg.confidence_at(cs[k].u, cs[k].v);
      if (label == id(SemanticClass::Unknown) || label >= kNumClasses || (cfg.reject_sky && label == id(SemanticClass::Sky)) ||
          c < cfg.min_confidence || c <= conf[i])
        continue;
      out.label[i] = label;
      conf[i] = c;
    }
  }
  if (stats) {
    FusionStats s;
    s.input_points = scan.size();
    std::size_t agree = 0;
    for (std::size_t i = 0; i < scan.size(); ++i) {
      s.in_fov += seen[i] > 0;
      s.occluded += seen[i] == 1;
      if (out.label[i] == 0) continue;
      ++s.projected_points;
      if (scan.has_label() && scan.label[i] != 0) ++s.agreement_points, agree += scan.label[i] == out.label[i];
    }
    s.low_confidence = s.in_fov - s.occluded - s.projected_points;
    if (s.agreement_points > 0) s.label_agreement = double(agree) / double(s.agreement_points);
    *stats = s;
  }
  return out;
}

PointCloud fuse(const PointCloud& scan, const SE3& T_camera_lidar, const CameraModel& camera,
                const Segmentation& segmentation, const FusionConfig& config, FusionStats* stats) {
  const CameraView view{T_camera_lidar, camera, &segmentation};
  return fuse(scan, std::span<const CameraView>(&view, 1), config, stats);
}

PointCloud at_time(const PointCloud& scan, const std::function<SE3(double)>& T_world_lidar, double t_image) {
  if (!scan.has_time() || scan.empty()) return scan;
  // Poses on a 0.5 ms lattice over the scan (point i takes the nearest: < 1 mm at 2 m/s).
  constexpr double kStep = 5e-4;
  const auto [lo, hi] = std::minmax_element(scan.time.begin(), scan.time.end());
  const double t0 = scan.stamp + *lo;
  const std::size_t n = std::size_t(std::ceil((double(*hi) - double(*lo)) / kStep)) + 1;
  const SE3 T_ref_inv = T_world_lidar(t_image).inverse();
  std::vector<SE3> knots(n);
  for (std::size_t k = 0; k < n; ++k) knots[k] = T_ref_inv * T_world_lidar(t0 + double(k) * kStep);
  PointCloud out = scan;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const auto k = std::size_t(std::lround((scan.stamp + scan.time[i] - t0) / kStep));
    out.xyz[i] = knots[std::min(k, n - 1)] * scan.xyz[i];
  }
  return out;
}

}  // namespace sylva::fusion
