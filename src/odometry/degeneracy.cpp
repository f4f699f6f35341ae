// Registration degeneracy from the point-to-plane Hessian (issue 24).
#include "sylva/odometry/degeneracy.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

#include <Eigen/Eigenvalues>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "sylva/core/key_table.hpp"
#include "sylva/core/voxel_key.hpp"

namespace sylva::odometry {
namespace {

struct Plane {
  Eigen::Vector3d normal;
  bool ok = false;
};

// The surface normal at m: the least-variance direction of the map points around it,
// if they are thin enough to be a surface (a trunk's face, the ground, a bank), else none.
Plane local_plane(const VoxelHashMap& map, const Eigen::Vector3d& m, double max_planarity,
                  std::vector<Eigen::Vector3d>& scratch) {
  scratch.clear();
  // 3/4 voxel: ~30 points on a surface at KISS-ICP's spacing, 2-3 voxels per axis to look at; half a
  // voxel gave too few points to call a surface (test_degeneracy).
  map.neighbors(m, 0.75 * map.voxel_size(), scratch);
  Plane out;
  if (scratch.size() < 5) return out;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : scratch) mean += p;
  mean /= double(scratch.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : scratch) C.noalias() += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  const Eigen::Vector3d l = es.eigenvalues();  // ascending
  if (!(l[1] > 0.0) || l[0] > max_planarity * l[1]) return out;
  out.normal = es.eigenvectors().col(0);
  out.ok = true;
  return out;
}

// Eigenvalues ascending and the eigenvector of the smallest of a 3x3 block.
std::pair<Eigen::Vector3d, Eigen::Vector3d> weakest(const Eigen::Matrix3d& B) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(B);
  return {es.eigenvalues(), es.eigenvectors().col(0)};
}

Matrix6d floored_inverse(const Matrix6d& H) {
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(H);
  const Eigen::Matrix<double, 6, 1> l = es.eigenvalues();
  const double floor = std::max(1e-6 * l.maxCoeff(), 1e-12);
  const Eigen::Matrix<double, 6, 1> inv = l.cwiseMax(floor).cwiseInverse();
  const Matrix6d C = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  return 0.5 * (C + C.transpose());  // exactly symmetric, as a covariance message must be
}

struct PlaneSums {  // point-to-plane Gauss-Newton sums over the sampled correspondences
  Matrix6d H = Matrix6d::Zero();
  double chi = 0.0;
  std::size_t n = 0;
};

struct Correspondence {
  Eigen::Vector3d p, m;  // keypoint in the map, its nearest map point
  std::int32_t surface = -1;  // index of m's voxel among the surfaces; -1: no match
};

// The sampled keypoints' nearest map points, and one normal per map voxel they fall in: neighbouring
// keypoints mostly match the same voxel, whose normal is computed once (2-3x fewer PCAs).
PlaneSums plane_sums(const std::vector<Eigen::Vector3d>& keypoints, const VoxelHashMap& map, const SE3& pose,
                     const Eigen::Vector3d& origin, double max_distance, const DegeneracyOptions& opt) {
  const std::size_t stride = std::max<std::size_t>(1, keypoints.size() / std::max<std::size_t>(opt.max_samples, 1));
  std::vector<Correspondence> c((keypoints.size() + stride - 1) / stride);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, c.size(), 64), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      c[k].p = pose * keypoints[k * stride];
      const auto [m, dist] = map.closest_neighbor(c[k].p, max_distance);
      c[k].m = m;
      c[k].surface = dist < max_distance ? 0 : -1;
    }
  });
  KeyTable voxels(c.size());
  std::vector<Eigen::Vector3d> at;  // per surface: where its normal is taken (first match, in order)
  const double inv_voxel = 1.0 / map.voxel_size();
  for (Correspondence& x : c) {
    if (x.surface < 0) continue;
    x.surface = voxels.insert(pack_key(voxel_key(x.m, inv_voxel)), std::int32_t(at.size()));
    if (std::size_t(x.surface) == at.size()) at.push_back(x.m);
  }
  std::vector<Plane> planes(at.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, at.size(), 32), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<Eigen::Vector3d> scratch;
    for (std::size_t k = r.begin(); k != r.end(); ++k) planes[k] = local_plane(map, at[k], opt.max_planarity, scratch);
  });
  PlaneSums s;
  for (const Correspondence& x : c) {
    if (x.surface < 0 || !planes[std::size_t(x.surface)].ok) continue;
    const Eigen::Vector3d& n = planes[std::size_t(x.surface)].normal;
    // r = n^T (exp(dx) p - m), dx = [rho; phi] about the sensor: dr/d dx = [n^T, ((p - o) x n)^T].
    Eigen::Matrix<double, 6, 1> J;
    J.head<3>() = n;
    J.tail<3>() = (x.p - origin).cross(n);
    s.H.noalias() += J * J.transpose();
    const double r = n.dot(x.p - x.m);
    s.chi += r * r;
    ++s.n;
  }
  return s;
}

}  // namespace

Degeneracy assess_degeneracy(const std::vector<Eigen::Vector3d>& keypoints, const VoxelHashMap& map, const SE3& pose,
                             const Eigen::Vector3d& origin, double max_distance, const DegeneracyOptions& opt) {
  Degeneracy d;
  if (!opt.enabled || keypoints.empty() || map.empty()) return d;
  const PlaneSums s = plane_sums(keypoints, map, pose, origin, max_distance, opt);
  const Matrix6d& H = s.H;
  const double chi = s.chi;
  d.planes = s.n;
  if (d.planes < 12) return d;  // too few surfaces to judge (and to trust a covariance)
  d.assessed = true;
  const double inv_n = 1.0 / double(d.planes);
  std::tie(d.translation_eigenvalues, d.weak_translation) = weakest(H.topLeftCorner<3, 3>() * inv_n);
  std::tie(d.rotation_eigenvalues, d.weak_rotation) = weakest(H.bottomRightCorner<3, 3>() * inv_n);
  d.translation_degenerate = d.translation_ratio() < opt.min_translation_ratio;
  d.rotation_degenerate = d.rotation_ratio() < opt.min_rotation_ratio;
  d.degenerate = d.translation_degenerate || d.rotation_degenerate;
  // sigma^2 from the point-to-plane residuals, floored at 1 cm (the surfaces' own roughness).
  const double sigma2 = std::max(chi * inv_n, 1e-4);
  d.covariance = sigma2 * floored_inverse(H);
  return d;
}

SE3 hold_degenerate_directions(const SE3& registered, const SE3& predicted, const Degeneracy& d) {
  if (!d.degenerate) return registered;
  Eigen::Vector3d t = registered.translation();
  SO3 R = registered.so3();
  if (d.translation_degenerate) {
    const Eigen::Vector3d& u = d.weak_translation;
    t -= u * u.dot(t - predicted.translation());
  }
  if (d.rotation_degenerate) {
    const Eigen::Vector3d& u = d.weak_rotation;
    const Eigen::Vector3d phi = (R * predicted.so3().inverse()).log();  // left: R = exp(phi) R_pred
    R = SO3::exp(phi - u * u.dot(phi)) * predicted.so3();
  }
  return SE3(R, t);
}

}  // namespace sylva::odometry
