#include "sylva/core/lie.hpp"

#include <cmath>

#include <Eigen/SVD>

namespace sylva {
namespace {
// Below this angle the closed forms lose precision; Taylor series are exact to ~1e-16 there.
constexpr double kSmallAngle = 1e-4;
}  // namespace

Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return W;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& W) { return {W(2, 1), W(0, 2), W(1, 0)}; }

SO3::SO3(const Eigen::Quaterniond& q) : q_(q.normalized()) {}

SO3 SO3::from_matrix(const Eigen::Matrix3d& R) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return SO3(Eigen::Quaterniond(svd.matrixU() * D * svd.matrixV().transpose()));
}

SO3 SO3::exp(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const double half = 0.5 * theta;
  // sin(theta/2)/theta, series below kSmallAngle.
  const double k = theta < kSmallAngle ? 0.5 - theta * theta / 48.0 : std::sin(half) / theta;
  return SO3(Eigen::Quaterniond(std::cos(half), k * phi.x(), k * phi.y(), k * phi.z()));
}

SO3 SO3::from_rpy(double roll, double pitch, double yaw) {
  return SO3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX())));
}

Eigen::Vector3d SO3::log() const {
  // q and -q are the same rotation: take w >= 0 so the angle is in [0, pi].
  Eigen::Quaterniond q = q_;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double n = v.norm();
  if (n < kSmallAngle) {
    // theta = 2 atan2(n, w) ~ 2 n / w (1 - n^2 / (3 w^2)).
    const double w = q.w();
    return (2.0 / w) * (1.0 - n * n / (3.0 * w * w)) * v;
  }
  // atan2 stays accurate near pi, where w -> 0 (acos(w) would not).
  return (2.0 * std::atan2(n, q.w()) / n) * v;
}

Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d W = hat(phi);
  double a, b;  // (1 - cos)/theta^2, (theta - sin)/theta^3
  if (theta < kSmallAngle) {
    const double t2 = theta * theta;
    a = 0.5 - t2 / 24.0;
    b = 1.0 / 6.0 - t2 / 120.0;
  } else {
    const double t2 = theta * theta;
    a = (1.0 - std::cos(theta)) / t2;
    b = (theta - std::sin(theta)) / (t2 * theta);
  }
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

Eigen::Matrix3d so3_left_jacobian_inverse(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d W = hat(phi);
  double c;  // 1/theta^2 - (1 + cos)/(2 theta sin), written with cot(theta/2) so it stays finite at pi
  if (theta < kSmallAngle) {
    c = 1.0 / 12.0 + theta * theta / 720.0;
  } else {
    const double half = 0.5 * theta;
    c = 1.0 / (theta * theta) - std::cos(half) / (2.0 * theta * std::sin(half));
  }
  return Eigen::Matrix3d::Identity() - 0.5 * W + c * W * W;
}

SE3 SE3::from_matrix(const Eigen::Matrix4d& T) {
  return SE3(SO3::from_matrix(T.topLeftCorner<3, 3>()), T.topRightCorner<3, 1>());
}

SE3 SE3::from_matrix(const Eigen::Matrix<double, 3, 4>& T) {
  return SE3(SO3::from_matrix(T.leftCols<3>()), T.col(3));
}

SE3 SE3::exp(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  return SE3(SO3::exp(phi), so3_left_jacobian(phi) * rho);
}

Vector6d SE3::log() const {
  const Eigen::Vector3d phi = R_.log();
  Vector6d xi;
  xi.head<3>() = so3_left_jacobian_inverse(phi) * t_;
  xi.tail<3>() = phi;
  return xi;
}

SE3 SE3::inverse() const {
  const SO3 Rinv = R_.inverse();
  return SE3(Rinv, -(Rinv * t_));
}

Eigen::Matrix4d SE3::matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R_.matrix();
  T.topRightCorner<3, 1>() = t_;
  return T;
}

SE3 interpolate(const SE3& T0, const SE3& T1, double alpha) {
  return T0 * SE3::exp(alpha * (T0.inverse() * T1).log());
}

}  // namespace sylva
