// IMU motion model (D4.4 eq. 1-9) and deskewing (eq. 10, §3).
#include "sylva/odometry/deskew.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace sylva::odometry {

namespace {
// The samples with t in [t0, t1], in time order (the buffer may hold them out of order).
std::vector<const ImuSample*> samples_in(const std::vector<ImuSample>& samples, double t0, double t1) {
  std::vector<const ImuSample*> in;
  for (const auto& s : samples)
    if (s.t >= t0 && s.t <= t1) in.push_back(&s);
  std::sort(in.begin(), in.end(), [](const ImuSample* a, const ImuSample* b) { return a->t < b->t; });
  return in;
}
}  // namespace

ImuAverage average_imu(const std::vector<ImuSample>& samples, double t0, double t1, const SE3& T_base_imu,
                       const Eigen::Vector3d& gyro_bias) {
  ImuAverage out;
  const Eigen::Matrix3d R_BS = T_base_imu.rotation();
  const Eigen::Vector3d& t_BS = T_base_imu.translation();
  const std::vector<const ImuSample*> in = samples_in(samples, t0, t1);
  out.samples = in.size();
  out.valid = !in.empty();
  if (in.empty()) {
    out.max_gap_s = t1 - t0;
    return out;
  }
  double prev = t0;
  for (const ImuSample* s : in) out.max_gap_s = std::max(out.max_gap_s, s->t - prev), prev = s->t;
  out.max_gap_s = std::max(out.max_gap_s, t1 - prev);

  // Eq. 4 per sample; the angular acceleration is the least-squares slope over the interval.
  std::vector<Eigen::Vector3d> w(in.size());
  double t_mean = 0.0;
  Eigen::Vector3d w_mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < in.size(); ++i) {
    w[i] = R_BS * (in[i]->gyro - gyro_bias);
    t_mean += in[i]->t, w_mean += w[i];
  }
  t_mean /= double(in.size());
  w_mean /= double(in.size());
  Eigen::Vector3d w_dot = Eigen::Vector3d::Zero();
  double stt = 0.0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const double dt = in[i]->t - t_mean;
    stt += dt * dt;
    w_dot += dt * (w[i] - w_mean);
  }
  if (in.size() >= 3 && stt > 0.0) w_dot /= stt;
  else w_dot.setZero();

  // Eq. 5: specific force at the base origin, averaged (§2.2.1).
  Eigen::Vector3d a_mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < in.size(); ++i)
    a_mean += R_BS * in[i]->acc - w_dot.cross(t_BS) - w[i].cross(w[i].cross(t_BS));
  out.omega_B = w_mean;
  out.acc_B = a_mean / double(in.size());
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (const ImuSample* s : in) M += SO3::exp(w_mean * (s->t - t0)).matrix().transpose();
  out.mean_rotation_T = M / double(in.size());
  return out;
}

SE3 ImuMotionModel::delta(double dt) const {
  if (knots.empty()) {
    // Eq. 7-9 expressed relative to the base at the origin time.
    return SE3(SO3::exp(omega_B * dt), v0_B * dt + 0.5 * acc_kin_B * dt * dt);
  }
  // Last knot at or before dt (before the first: extrapolate from it).
  auto it = std::upper_bound(knots.begin(), knots.end(), dt, [](double t, const Knot& k) { return t < k.dt; });
  const Knot& k = it == knots.begin() ? knots.front() : *(it - 1);
  const double s = dt - k.dt;
  return SE3(k.T.so3() * SO3::exp(k.omega * s), k.T.translation() + k.v * s + 0.5 * k.acc * s * s);
}

ImuMotionModel make_motion_model_from_samples(const std::vector<ImuSample>& samples, double t0, double t1,
                                              const SE3& T_base_imu, const Eigen::Vector3d& gyro_bias,
                                              const Eigen::Vector3d& v0_B, const SO3& R_NB, double gravity) {
  ImuMotionModel m;
  m.v0_B = v0_B;
  const std::vector<const ImuSample*> in = samples_in(samples, t0, t1);
  if (in.empty() || t1 <= t0) return m;
  const Eigen::Matrix3d R_BS = T_base_imu.rotation();
  const Eigen::Vector3d& t_BS = T_base_imu.translation();
  const std::size_t n = in.size();
  std::vector<Eigen::Vector3d> w(n), a(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = R_BS * (in[i]->gyro - gyro_bias);  // eq. 4
  for (std::size_t i = 0; i < n; ++i) {
    // Eq. 5 per sample; angular acceleration by central differences of the rate.
    const std::size_t lo = i > 0 ? i - 1 : i, hi = i + 1 < n ? i + 1 : i;
    const double span = in[hi]->t - in[lo]->t;
    const Eigen::Vector3d w_dot = span > 0.0 ? Eigen::Vector3d((w[hi] - w[lo]) / span) : Eigen::Vector3d::Zero();
    a[i] = R_BS * in[i]->acc - w_dot.cross(t_BS) - w[i].cross(w[i].cross(t_BS));
  }
  const Eigen::Vector3d g0 = R_NB.inverse() * Eigen::Vector3d(0, 0, -gravity);  // g^N in the base frame at t0
  // Between two samples the mean of both (trapezoid: no half-sample lag); before the first and
  // after the last sample, that sample.
  SE3 T;
  Eigen::Vector3d v = v0_B;
  double tau = 0.0;
  for (std::size_t i = 0; i <= n; ++i) {
    const double until = (i < n ? in[i]->t : t1) - t0;
    const double h = until - tau;
    if (h > 0.0) {
      const std::size_t lo = i > 0 ? i - 1 : 0, hi = std::min(i, n - 1);
      const Eigen::Vector3d w_seg = 0.5 * (w[lo] + w[hi]);
      const Eigen::Vector3d acc = T.so3() * SO3::exp(0.5 * h * w_seg) * (0.5 * (a[lo] + a[hi])) + g0;  // eq. 1, origin frame
      m.knots.push_back({tau, T, v, w_seg, acc});
      T = SE3(T.so3() * SO3::exp(w_seg * h), T.translation() + v * h + 0.5 * acc * h * h);
      v += acc * h;
      tau = until;
    }
  }
  if (m.knots.empty()) return m;
  const double dt = t1 - t0;
  m.acc_kin_B = (v - v0_B) / dt;
  m.omega_B = T.so3().log() / dt;
  return m;
}

ImuMotionModel make_motion_model(const ImuAverage& imu, const Eigen::Vector3d& v0_B, const SO3& R_NB,
                                 double gravity) {
  ImuMotionModel m;
  m.v0_B = v0_B;
  m.omega_B = imu.omega_B;
  // Eq. 1: a = a_* - g  =>  a_* = a + g^B, g^B(t_i) = (R_NB exp(omega (t_i - t0)))^T g^N, averaged.
  m.acc_kin_B = imu.acc_B + imu.mean_rotation_T * (R_NB.inverse() * Eigen::Vector3d(0, 0, -gravity));
  return m;
}

namespace {
// Points come in firing order, and a spinning LiDAR fires all rings of a column at one time: the
// pose is evaluated once per distinct time in a chunk, not once per point.
template <class F>
std::vector<Eigen::Vector3d> transform_each(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& times,
                                            F&& pose_at) {
  std::vector<Eigen::Vector3d> out(points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 1024), [&](const auto& r) {
    double last = std::numeric_limits<double>::quiet_NaN();
    SE3 T;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      if (times[i] != last) T = pose_at(times[i]), last = times[i];
      out[i] = T * points[i];
    }
  });
  return out;
}
}  // namespace

std::vector<Eigen::Vector3d> deskew_imu(const std::vector<Eigen::Vector3d>& points,
                                        const std::vector<double>& times, const ImuMotionModel& model,
                                        double t_origin, double t_ref) {
  // Eq. 10: p(t) = T(t, t0) T(t0, t_i) p_i, both from the motion model.
  const SE3 T_ref_inv = model.delta(t_ref - t_origin).inverse();
  return transform_each(points, times, [&](double t) { return T_ref_inv * model.delta(t - t_origin); });
}

std::vector<Eigen::Vector3d> deskew_constant_velocity(const std::vector<Eigen::Vector3d>& points,
                                                      const std::vector<double>& times, const Vector6d& xi,
                                                      double t_ref) {
  return transform_each(points, times, [&](double t) { return SE3::exp((t - t_ref) * xi); });
}

PointCloud redeskew(const PointCloud& scan_B, const SE3& T_start, double t_start, const SE3& T_end, double t_end,
                    double min_range, double max_range, const Eigen::Vector3d& sensor_origin_B,
                    std::vector<std::uint32_t>* kept) {
  std::vector<std::size_t> keep;
  keep.reserve(scan_B.size());
  const double lo = min_range * min_range, hi = max_range * max_range;
  for (std::size_t i = 0; i < scan_B.size(); ++i) {
    const double r2 = (scan_B.xyz[i] - sensor_origin_B).squaredNorm();
    if (std::isfinite(r2) && r2 >= lo && r2 <= hi) keep.push_back(i);
  }
  PointCloud out = select(scan_B, keep);
  if (kept) kept->assign(keep.begin(), keep.end());
  if (!out.has_time()) return out;
  const double span = t_end - t_start;
  // §3: pose at t_i by interpolation in se(3) (interpolate() with its log taken once), then to the
  // end pose (eq. 10).
  const SE3 T_end_start = T_end.inverse() * T_start;
  const Vector6d xi = (T_start.inverse() * T_end).log();
  std::vector<double> times(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) times[i] = out.stamp + double(out.time[i]);
  out.xyz = transform_each(out.xyz, times, [&](double t) {
    return T_end_start * SE3::exp((span > 0.0 ? (t - t_start) / span : 1.0) * xi);
  });
  return out;
}

WorldScan world_scan(const PointCloud& scan_L, const SE3& T_base_lidar, const SE3& T_start, const SE3& T_end,
                     double min_range) {
  const auto [t_start, t_end] = scan_time_span(scan_L);
  const PointCloud d = redeskew(transformed(scan_L, T_base_lidar), T_start, t_start, T_end, t_end, min_range,
                                std::numeric_limits<double>::infinity(), T_base_lidar.translation());
  WorldScan w;
  w.points.resize(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) w.points[i] = T_end * d.xyz[i];
  w.labels = d.label;
  w.origin = T_end * T_base_lidar.translation();
  return w;
}

}  // namespace sylva::odometry
