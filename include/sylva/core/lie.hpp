#pragma once
// SO(3) and SE(3) with exp/log and interpolation in se(3).
// Tangent vectors of SE(3) are ordered [rho (translation part); phi (rotation)],
// as in Sophus and KISS-ICP. D4.4 §3 re-deskews by interpolating the scan start
// and end poses in se(3): interpolate() below.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sylva {

using Vector6d = Eigen::Matrix<double, 6, 1>;

Eigen::Matrix3d hat(const Eigen::Vector3d& w);
Eigen::Vector3d vee(const Eigen::Matrix3d& W);

class SO3 {
 public:
  SO3() : q_(Eigen::Quaterniond::Identity()) {}
  // Normalises q.
  explicit SO3(const Eigen::Quaterniond& q);
  // Projects R onto the nearest rotation (handles slightly non-orthonormal input).
  static SO3 from_matrix(const Eigen::Matrix3d& R);
  static SO3 exp(const Eigen::Vector3d& phi);
  // R = Rz(yaw) Ry(pitch) Rx(roll) (ZYX Euler angles, radians; roll about x, pitch about y).
  static SO3 from_rpy(double roll, double pitch, double yaw);
  // Rotation vector with angle in [0, pi]; well conditioned near 0 and near pi.
  Eigen::Vector3d log() const;

  SO3 inverse() const { return SO3(q_.conjugate()); }
  SO3 operator*(const SO3& o) const { return SO3(q_ * o.q_); }
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return q_ * p; }
  Eigen::Matrix3d matrix() const { return q_.toRotationMatrix(); }
  const Eigen::Quaterniond& quaternion() const { return q_; }

 private:
  Eigen::Quaterniond q_;
};

class SE3 {
 public:
  SE3() : t_(Eigen::Vector3d::Zero()) {}
  SE3(const SO3& R, const Eigen::Vector3d& t) : R_(R), t_(t) {}
  SE3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) : R_(q), t_(t) {}
  // From a 4x4 or the top 3x4 of a homogeneous matrix; the rotation is re-orthonormalised.
  static SE3 from_matrix(const Eigen::Matrix4d& T);
  static SE3 from_matrix(const Eigen::Matrix<double, 3, 4>& T);
  static SE3 exp(const Vector6d& xi);
  Vector6d log() const;

  SE3 inverse() const;
  SE3 operator*(const SE3& o) const { return SE3(R_ * o.R_, R_ * o.t_ + t_); }
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return R_ * p + t_; }
  Eigen::Matrix4d matrix() const;
  Eigen::Matrix<double, 3, 4> matrix3x4() const { return matrix().topRows<3>(); }

  const SO3& so3() const { return R_; }
  const Eigen::Vector3d& translation() const { return t_; }
  Eigen::Matrix3d rotation() const { return R_.matrix(); }

 private:
  SO3 R_;
  Eigen::Vector3d t_;
};

// Left Jacobian of SO(3) and its inverse (used by SE(3) exp/log).
Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& phi);
Eigen::Matrix3d so3_left_jacobian_inverse(const Eigen::Vector3d& phi);

// Pose at fraction alpha between T0 (alpha = 0) and T1 (alpha = 1), on the
// geodesic T0 * exp(alpha * log(T0^-1 * T1)) (D4.4 §3, re-deskewing).
SE3 interpolate(const SE3& T0, const SE3& T1, double alpha);

}  // namespace sylva
