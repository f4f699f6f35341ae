// Point-to-point ICP + gravity term, Gauss-Newton on SE(3) (D4.4 eq. 11-16).
#include "sylva/odometry/registration.hpp"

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
          const auto [m, d] = map.closest_neighbor(p);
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
                                   const SE3& initial_guess, const IcpOptions& opt, const GravityPrior& gravity) {
  RegistrationResult out;
  out.pose = initial_guess;
  if (keypoints.empty() || map.empty()) return out;
  SE3 T = initial_guess;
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

void AdaptiveThreshold::update(const SE3& dev) {
  const double theta = dev.so3().log().norm();
  const double model_error = dev.translation().norm() + 2.0 * max_range_ * std::sin(0.5 * theta);
  if (model_error > min_motion_th_) {
    model_sse_ += model_error * model_error;
    ++num_samples_;
  }
}

double AdaptiveThreshold::threshold() const {
  if (num_samples_ < 1) return initial_threshold_;
  return std::sqrt(model_sse_ / double(num_samples_));
}

}  // namespace sylva::odometry
