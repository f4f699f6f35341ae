#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sylva/core/lie.hpp"

using namespace sylva;

namespace {

std::mt19937 rng(42);

Eigen::Vector3d random_unit() {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

SE3 random_pose(double max_angle) {
  std::uniform_real_distribution<double> a(0.0, max_angle), t(-50.0, 50.0);
  return SE3(SO3::exp(a(rng) * random_unit()), Eigen::Vector3d(t(rng), t(rng), t(rng)));
}

double pose_distance(const SE3& A, const SE3& B) {
  return (A.matrix() - B.matrix()).cwiseAbs().maxCoeff();
}

// Rodrigues' formula written out: the independent closed form.
Eigen::Matrix3d rodrigues(const Eigen::Vector3d& axis, double angle) {
  const Eigen::Matrix3d K = hat(axis);
  return Eigen::Matrix3d::Identity() + std::sin(angle) * K + (1.0 - std::cos(angle)) * K * K;
}

}  // namespace

TEST(SO3, ExpMatchesRodrigues) {
  for (double angle : {0.0, 1e-9, 1e-5, 0.3, 1.0, 2.5, M_PI - 1e-6, M_PI}) {
    const Eigen::Vector3d axis = random_unit();
    const Eigen::Matrix3d R = SO3::exp(angle * axis).matrix();
    EXPECT_LT((R - rodrigues(axis, angle)).cwiseAbs().maxCoeff(), 1e-12) << angle;
  }
}

TEST(SO3, LogOfKnownRotations) {
  // 90 deg about z.
  Eigen::Matrix3d Rz;
  Rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_LT((SO3::from_matrix(Rz).log() - Eigen::Vector3d(0, 0, M_PI / 2)).norm(), 1e-12);
  // 180 deg about x: log must have angle pi about +-x.
  const Eigen::Matrix3d Rx = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Vector3d w = SO3::from_matrix(Rx).log();
  EXPECT_NEAR(w.norm(), M_PI, 1e-12);
  EXPECT_NEAR(std::abs(w.x()), M_PI, 1e-12);
  EXPECT_LT(SO3().log().norm(), 1e-15);
}

TEST(SO3, LogExpRoundTripSmallAndNearPi) {
  for (double angle : {1e-12, 1e-8, 1e-5, 1e-4, 2e-4, 0.5, 3.0, M_PI - 1e-4, M_PI - 1e-7}) {
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3d w = angle * random_unit();
      const Eigen::Vector3d w2 = SO3::exp(w).log();
      EXPECT_LT((w - w2).norm(), 1e-9) << "angle " << angle;
    }
  }
}

TEST(SE3, ExpLogRoundTripOverRandomPoses) {
  for (double max_angle : {1e-6, 0.1, 1.0, M_PI - 1e-3}) {
    for (int k = 0; k < 500; ++k) {
      const SE3 T = random_pose(max_angle);
      EXPECT_LT(pose_distance(SE3::exp(T.log()), T), 1e-9) << "max_angle " << max_angle;
    }
  }
  // Exactly at pi the rotation axis sign is ambiguous but exp(log(T)) is still T.
  const SE3 Tpi(SO3::exp(M_PI * Eigen::Vector3d(0, 0, 1)), Eigen::Vector3d(1, 2, 3));
  EXPECT_LT(pose_distance(SE3::exp(Tpi.log()), Tpi), 1e-9);
}

TEST(SE3, ExpOfPureTranslationAndScrewMotion) {
  Vector6d xi = Vector6d::Zero();
  xi.head<3>() << 1.0, -2.0, 3.0;
  EXPECT_LT((SE3::exp(xi).translation() - Eigen::Vector3d(1, -2, 3)).norm(), 1e-15);
  // A rotation by theta about the z axis through c is exp of xi = (-w x c, w), w = theta z.
  const double theta = 1.2;
  const Eigen::Vector3d c(2.0, 0.0, 0.0), w(0, 0, theta);
  xi.head<3>() = -w.cross(c);
  xi.tail<3>() = w;
  const SE3 T = SE3::exp(xi);
  // The centre of rotation is a fixed point.
  EXPECT_LT((T * c - c).norm(), 1e-12);
  // The origin rotates about c: closed form.
  const Eigen::Vector3d expected = c + Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) * (-c);
  EXPECT_LT((T * Eigen::Vector3d::Zero() - expected).norm(), 1e-12);
}

TEST(SE3, CompositionAndInverse) {
  for (int k = 0; k < 100; ++k) {
    const SE3 A = random_pose(3.0), B = random_pose(3.0);
    EXPECT_LT(((A * B).matrix() - A.matrix() * B.matrix()).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT(pose_distance(A * A.inverse(), SE3()), 1e-12);
    const Eigen::Vector3d p(1.0, -4.0, 7.0);
    EXPECT_LT((A * p - (A.matrix() * p.homogeneous()).head<3>()).norm(), 1e-10);
  }
}

TEST(SE3, LeftJacobianInverseIsInverse) {
  for (double angle : {1e-6, 0.2, 2.0, 3.1}) {
    const Eigen::Vector3d phi = angle * random_unit();
    const Eigen::Matrix3d I = so3_left_jacobian(phi) * so3_left_jacobian_inverse(phi);
    EXPECT_LT((I - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-10) << angle;
  }
}

TEST(SE3, FromMatrixReorthonormalises) {
  Eigen::Matrix4d M = random_pose(2.0).matrix();
  Eigen::Matrix4d noisy = M;
  noisy.topLeftCorner<3, 3>() *= 1.0 + 1e-7;  // as in a KITTI poses file with 9 digits
  const SE3 T = SE3::from_matrix(noisy);
  EXPECT_LT((T.rotation().transpose() * T.rotation() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((T.matrix() - M).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(SE3, InterpolateEndpointsAndConstantTwist) {
  for (int k = 0; k < 100; ++k) {
    const SE3 T0 = random_pose(3.0), T1 = random_pose(3.0);
    EXPECT_LT(pose_distance(interpolate(T0, T1, 0.0), T0), 1e-9);
    EXPECT_LT(pose_distance(interpolate(T0, T1, 1.0), T1), 1e-9);
  }
  // Constant body twist: T(t) = T0 exp(t xi). Interpolation must reproduce T(alpha)
  // exactly (D4.4 §3: constant-velocity motion within a scan).
  Vector6d xi;
  xi << 1.0, 0.2, -0.1, 0.05, -0.3, 0.8;
  const SE3 T0 = random_pose(1.0);
  const SE3 T1 = T0 * SE3::exp(xi);
  for (double a : {0.1, 0.25, 0.5, 0.9}) {
    EXPECT_LT(pose_distance(interpolate(T0, T1, a), T0 * SE3::exp(a * xi)), 1e-12) << a;
  }
  // Midpoint of a pure yaw of 90 deg is a yaw of 45 deg.
  const SE3 Y(SO3::exp(Eigen::Vector3d(0, 0, M_PI / 2)), Eigen::Vector3d(2, 0, 0));
  const SE3 mid = interpolate(SE3(), Y, 0.5);
  EXPECT_NEAR(mid.so3().log().z(), M_PI / 4, 1e-12);
}

TEST(SO3, FromRpyIsZyx) {
  const double r = 0.3, p = -0.7, y = 2.1;
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                   Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                                   Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_LT((SO3::from_rpy(r, p, y).matrix() - expected).cwiseAbs().maxCoeff(), 1e-12);
}
