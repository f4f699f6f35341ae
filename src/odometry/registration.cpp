// Point-to-point ICP + gravity term, Gauss-Newton on SE(3) (D4.4 eq. 11-16).
#include "sylva/odometry/registration.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

namespace sylva::odometry {

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct Accumulator {
  Matrix6d H = Matrix6d::Zero();
  Vector6d b = Vector6d::Zero();
  double chi = 0.0;  // sum of squared residuals (eq. 12 numerator)
  std::size_t n = 0;
  Accumulator& operator+=(const Accumulator& o) {
    H += o.H, b += o.b, chi += o.chi, n += o.n;
    return *this;
  }
};

// One linearisation: correspondences within max_distance, Geman-McClure weights.
Accumulator linearise(const std::vector<Eigen::Vector3d>& keypoints, const VoxelHashMap& map, const SE3& T,
                      double max_distance, double kernel) {
  const double k2 = kernel * kernel;
  // Fixed grain + simple partitioning: the same split and summation order on every run.
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, keypoints.size(), 256), Accumulator{},
      [&](const tbb::blocked_range<std::size_t>& r, Accumulator acc) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const Eigen::Vector3d p = T * keypoints[i];
          const auto [m, d] = map.closest_neighbor(p, max_distance);
          if (!(d < max_distance)) continue;
          const Eigen::Vector3d res = p - m;  // eq. 11
          const double r2 = res.squaredNorm();
          const double w = k2 / ((kernel + r2) * (kernel + r2));  // Geman-McClure (KISS-ICP)
          Eigen::Matrix<double, 3, 6> J;
          J.leftCols<3>().setIdentity();
          J.rightCols<3>() = -hat(p);  // d(exp(dx) p)/d dx at dx = 0, dx = [rho; phi]
          acc.H.noalias() += w * J.transpose() * J;
          acc.b.noalias() += w * J.transpose() * res;
          acc.chi += r2;
          ++acc.n;
        }
        return acc;
      },
      [](Accumulator a, const Accumulator& b) { return a += b; });
}

}  // namespace

RegistrationResult register_points(const std::vector<Eigen::Vector3d>& keypoints, const VoxelHashMap& map,
                                   const SE3& initial_guess, const IcpOptions& opt, const GravityPrior& gravity,
                                   const MotionPrior& prior) {
  RegistrationResult out;
  out.pose = initial_guess;
  if (keypoints.empty() || map.empty()) return out;
  SE3 T = initial_guess;
  double w_rot = 0.0, w_trans = 0.0;
  for (int it = 0; it < opt.max_iterations; ++it) {
    const Accumulator acc = linearise(keypoints, map, T, opt.max_correspondence_distance, opt.kernel_scale);
    out.iterations = it + 1;
    out.correspondences = acc.n;
    if (acc.n < 6) break;
    const double inv_n = 1.0 / double(acc.n);
    out.chi_icp = acc.chi * inv_n;       // eq. 12
    if (it == 0) out.beta = out.chi_icp;  // eq. 15: chi_icp at the initial guess
    // Eq. 14: chi = chi_icp + chi_ori / beta; the ICP part is a mean (eq. 12).
    Matrix6d H = acc.H * inv_n;
    Vector6d b = acc.b * inv_n;
    if (gravity.enabled && out.beta > 0.0) {
      const double wg = gravity.weight / std::max(out.beta, 1e-12);
      const Eigen::Vector3d Ra = T.so3() * gravity.acc_B;
      const Eigen::Vector3d r = Ra + gravity.g_N;  // eq. 13
      Eigen::Matrix<double, 3, 6> J = Eigen::Matrix<double, 3, 6>::Zero();
      J.rightCols<3>() = -hat(Ra);  // only the rotation enters chi_ori
      H.noalias() += wg * J.transpose() * J;
      b.noalias() += wg * J.transpose() * r;
    }
    if (prior.enabled) {
      if (it == 0) {
        w_rot = prior.kappa_rotation * H.bottomRightCorner<3, 3>().trace() / 3.0;
        w_trans = prior.kappa_translation * H.topLeftCorner<3, 3>().trace() / 3.0;
      }
      // Left perturbation T <- exp([rho; phi]) T: R <- exp(phi) R, t <- t + rho + phi x t.
      const Eigen::Vector3d r_R = (prior.T_pred.so3().inverse() * T.so3()).log();  // ~ r0 + R^T phi
      const Eigen::Matrix3d J_R = T.rotation().transpose();
      H.bottomRightCorner<3, 3>().noalias() += w_rot * J_R.transpose() * J_R;
      b.tail<3>().noalias() += w_rot * J_R.transpose() * r_R;
      const Eigen::Vector3d r_t = T.translation() - prior.T_pred.translation();
      Eigen::Matrix<double, 3, 6> J_t;
      J_t.leftCols<3>().setIdentity();
      J_t.rightCols<3>() = -hat(T.translation());
      H.noalias() += w_trans * J_t.transpose() * J_t;
      b.noalias() += w_trans * J_t.transpose() * r_t;
    }
    const Vector6d dx = H.ldlt().solve(-b);  // eq. 16
    if (!dx.allFinite()) break;
    T = SE3::exp(dx) * T;
    if (dx.norm() < opt.convergence_criterion) {
      out.converged = true;
      break;
    }
  }
  out.pose = T;
  return out;
}

namespace {
double model_error(const SE3& T, double max_range) {
  const double theta = T.so3().log().norm();
  return T.translation().norm() + 2.0 * max_range * std::sin(0.5 * theta);
}
}  // namespace

void AdaptiveThreshold::update(const SE3& dev, const SE3& motion) {
  if (model_error(motion, max_range_) <= min_motion_th_) return;
  const double e = model_error(dev, max_range_);
  model_sse_ += e * e;
  ++num_samples_;
}

double AdaptiveThreshold::threshold() const {
  if (num_samples_ < 1) return initial_threshold_;
  return std::max(min_threshold_, std::sqrt(model_sse_ / double(num_samples_)));
}

}  // namespace sylva::odometry
