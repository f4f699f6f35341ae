// LiDAR-only sweep registration: start and end poses, se(3)-interpolated points (CT-ICP's elastic
// model; D4.4 eq. 10-12, 16).
#include "sylva/odometry/sweep_registration.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

namespace sylva::odometry {
namespace {

using Matrix12d = Eigen::Matrix<double, 12, 12>;
using Vector12d = Eigen::Matrix<double, 12, 1>;

// sum over correspondences of the three alpha-weighted blocks of the rigid information.
struct SweepAccumulator {
  Matrix6d A_ss = Matrix6d::Zero(), A_se = Matrix6d::Zero(), A_ee = Matrix6d::Zero();
  Vector6d g_s = Vector6d::Zero(), g_e = Vector6d::Zero();
  double chi = 0.0;
  std::size_t n = 0;
  SweepAccumulator& operator+=(const SweepAccumulator& o) {
    A_ss += o.A_ss, A_se += o.A_se, A_ee += o.A_ee, g_s += o.g_s, g_e += o.g_e, chi += o.chi, n += o.n;
    return *this;
  }
};

// One linearisation. A point at alpha moves with a left perturbation of the start (dx_s) and end
// (dx_e) poses by about exp((1 - alpha) dx_s + alpha dx_e): J = [(1 - alpha) J_r, alpha J_r] with
// J_r = [I, -[w]x] the rigid Jacobian (first order in the sweep's own motion, <= 0.1 rad).
SweepAccumulator linearise_sweep(const std::vector<Eigen::Vector3d>& world, const std::vector<double>& alpha,
                                 const VoxelHashMap& map, double max_distance, double kernel) {
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, world.size(), 256), SweepAccumulator{},
      [&](const tbb::blocked_range<std::size_t>& r, SweepAccumulator acc) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const Eigen::Vector3d& p = world[i];
          const auto [m, d] = map.closest_neighbor(p, max_distance);
          if (!(d < max_distance)) continue;
          const Eigen::Vector3d res = p - m;  // eq. 11
          const double r2 = res.squaredNorm();
          const double w = kernel * kernel / ((kernel + r2) * (kernel + r2));  // Geman-McClure
          Eigen::Matrix<double, 3, 6> J;
          J.leftCols<3>().setIdentity();
          J.rightCols<3>() = -hat(p);
          const Matrix6d A = w * J.transpose() * J;
          const Vector6d g = w * J.transpose() * res;
          const double a = alpha[i], b = 1.0 - a;
          acc.A_ss.noalias() += (b * b) * A, acc.A_se.noalias() += (a * b) * A, acc.A_ee.noalias() += (a * a) * A;
          acc.g_s.noalias() += b * g, acc.g_e.noalias() += a * g;
          acc.chi += r2;
          ++acc.n;
        }
        return acc;
      },
      [](SweepAccumulator a, const SweepAccumulator& b) { return a += b; });
}

// The location-consistency prior on the start pose (as MotionPrior, registration.cpp): rotation
// log(R_prev^T R_s) and position t_s - t_prev, weights kappa times the ICP's mean information.
void add_start_prior(Matrix12d& H, Vector12d& b, const SE3& T_s, const SweepPrior& prior, double w_rot, double w_trans) {
  const Eigen::Vector3d r_R = (prior.T_start.so3().inverse() * T_s.so3()).log();
  const Eigen::Matrix3d J_R = T_s.rotation().transpose();
  H.block<3, 3>(3, 3).noalias() += w_rot * J_R.transpose() * J_R;
  b.segment<3>(3).noalias() += w_rot * J_R.transpose() * r_R;
  Eigen::Matrix<double, 3, 6> J_t;
  J_t.leftCols<3>().setIdentity();
  J_t.rightCols<3>() = -hat(T_s.translation());
  H.topLeftCorner<6, 6>().noalias() += w_trans * J_t.transpose() * J_t;
  b.head<6>().noalias() += w_trans * J_t.transpose() * (T_s.translation() - prior.T_start.translation());
}

}  // namespace

std::vector<Eigen::Vector3d> Sweep::place(const SE3& T_s, const SE3& T_e) const {
  const Vector6d xi = (T_s.inverse() * T_e).log();
  std::vector<Eigen::Vector3d> out(points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 512), [&](const auto& r) {
    double last = std::numeric_limits<double>::quiet_NaN();
    SE3 T;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      if (alpha[i] != last) T = T_s * SE3::exp(alpha[i] * xi), last = alpha[i];
      out[i] = T * points[i];
    }
  });
  return out;
}

std::vector<Eigen::Vector3d> Sweep::deskewed(const SE3& T_s, const SE3& T_e) const {
  std::vector<Eigen::Vector3d> out = place(T_s, T_e);
  const SE3 T_e_inv = T_e.inverse();
  for (auto& p : out) p = T_e_inv * p;
  return out;
}

SweepResult register_sweep(const Sweep& sweep, const VoxelHashMap& map, const SE3& start_guess, const SE3& end_guess,
                           const IcpOptions& opt, const SweepPrior& prior) {
  SweepResult out;
  out.start = start_guess, out.end = end_guess;
  if (sweep.points.empty() || map.empty()) return out;
  SE3 T_s = start_guess, T_e = end_guess;
  double w_rot = 0.0, w_trans = 0.0;
  for (int it = 0; it < opt.max_iterations; ++it) {
    const SweepAccumulator acc =
        linearise_sweep(sweep.place(T_s, T_e), sweep.alpha, map, opt.max_correspondence_distance, opt.kernel_scale);
    out.iterations = it + 1;
    out.correspondences = acc.n;
    out.hessian = acc.A_ss + acc.A_se + acc.A_se.transpose() + acc.A_ee;
    if (acc.n < 12) break;
    const double inv_n = 1.0 / double(acc.n);
    out.chi_icp = acc.chi * inv_n;
    Matrix12d H;
    H << acc.A_ss, acc.A_se, acc.A_se.transpose(), acc.A_ee;
    H *= inv_n;
    Vector12d b;
    b << acc.g_s * inv_n, acc.g_e * inv_n;
    if (it == 0) {  // mean rigid information, as MotionPrior
      w_rot = prior.kappa_rotation * out.hessian.bottomRightCorner<3, 3>().trace() * inv_n / 3.0;
      w_trans = prior.kappa_translation * out.hessian.topLeftCorner<3, 3>().trace() * inv_n / 3.0;
    }
    add_start_prior(H, b, T_s, prior, w_rot, w_trans);
    const Vector12d dx = H.ldlt().solve(-b);  // eq. 16
    if (!dx.allFinite()) break;
    T_s = SE3::exp(dx.head<6>()) * T_s;
    T_e = SE3::exp(dx.tail<6>()) * T_e;
    if (dx.tail<6>().norm() < opt.convergence_criterion && dx.head<6>().norm() < opt.convergence_criterion) {
      out.converged = true;
      break;
    }
  }
  out.start = T_s, out.end = T_e;
  return out;
}

}  // namespace sylva::odometry
