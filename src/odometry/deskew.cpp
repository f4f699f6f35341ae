// IMU motion model (D4.4 eq. 1-9) and deskewing (eq. 10, §3).
#include "sylva/odometry/deskew.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace sylva::odometry {

ImuAverage average_imu(const std::vector<ImuSample>& samples, double t0, double t1, const SE3& T_base_imu,
                       const Eigen::Vector3d& gyro_bias) {
  ImuAverage out;
  const Eigen::Matrix3d R_BS = T_base_imu.rotation();
  const Eigen::Vector3d& t_BS = T_base_imu.translation();
  std::vector<const ImuSample*> in;
  for (const auto& s : samples)
    if (s.t >= t0 && s.t <= t1) in.push_back(&s);
  std::sort(in.begin(), in.end(), [](const ImuSample* a, const ImuSample* b) { return a->t < b->t; });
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
  // Eq. 7-9 expressed relative to the base at the origin time.
  return SE3(SO3::exp(omega_B * dt), v0_B * dt + 0.5 * acc_kin_B * dt * dt);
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
template <class F>
std::vector<Eigen::Vector3d> transform_each(const std::vector<Eigen::Vector3d>& points, F&& pose_of) {
  std::vector<Eigen::Vector3d> out(points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 1024), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) out[i] = pose_of(i) * points[i];
  });
  return out;
}
}  // namespace

std::vector<Eigen::Vector3d> deskew_imu(const std::vector<Eigen::Vector3d>& points,
                                        const std::vector<double>& times, const ImuMotionModel& model,
                                        double t_origin, double t_ref) {
  // Eq. 10: p(t) = T(t, t0) T(t0, t_i) p_i, both from the motion model.
  const SE3 T_ref_inv = model.delta(t_ref - t_origin).inverse();
  return transform_each(points, [&](std::size_t i) { return T_ref_inv * model.delta(times[i] - t_origin); });
}

std::vector<Eigen::Vector3d> deskew_constant_velocity(const std::vector<Eigen::Vector3d>& points,
                                                      const std::vector<double>& times, const Vector6d& xi,
                                                      double t_ref) {
  return transform_each(points, [&](std::size_t i) { return SE3::exp((times[i] - t_ref) * xi); });
}

PointCloud redeskew(const PointCloud& scan_B, const SE3& T_start, double t_start, const SE3& T_end, double t_end,
                    double min_range, double max_range, const Eigen::Vector3d& sensor_origin_B) {
  std::vector<std::size_t> keep;
  keep.reserve(scan_B.size());
  const double lo = min_range * min_range, hi = max_range * max_range;
  for (std::size_t i = 0; i < scan_B.size(); ++i) {
    const double r2 = (scan_B.xyz[i] - sensor_origin_B).squaredNorm();
    if (std::isfinite(r2) && r2 >= lo && r2 <= hi) keep.push_back(i);
  }
  PointCloud out = select(scan_B, keep);
  if (!out.has_time()) return out;
  const SE3 T_end_inv = T_end.inverse();
  const double span = t_end - t_start;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.size(), 1024), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const double ti = out.stamp + double(out.time[i]);
      const double alpha = span > 0.0 ? (ti - t_start) / span : 1.0;
      // §3: pose at t_i by interpolation in se(3), then to the end pose (eq. 10).
      out.xyz[i] = T_end_inv * (interpolate(T_start, T_end, alpha) * out.xyz[i]);
    }
  });
  return out;
}

}  // namespace sylva::odometry
