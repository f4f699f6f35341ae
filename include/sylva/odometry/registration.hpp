#pragma once
// Point-to-point ICP with a Geman-McClure kernel (eq. 11-12), the gravity-alignment
// term (eq. 13-15) and Gauss-Newton on SE(3) (eq. 16); KISS-ICP's adaptive threshold.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/lie.hpp"
#include "sylva/odometry/voxel_hash_map.hpp"

namespace sylva::odometry {

// chi_ori = ||R a_hat + g^N||^2 (eq. 13), weighted by 1 / beta, beta = chi_icp(initial guess) (eq. 15).
struct GravityPrior {
  bool enabled = false;
  Eigen::Vector3d acc_B = Eigen::Vector3d::Zero();  // averaged specific force, base frame
  Eigen::Vector3d g_N = Eigen::Vector3d(0, 0, -9.81);
  double weight = 1.0;  // extra factor on 1 / beta (1 = eq. 14 as written)
};

// The IMU prediction as a prior on the pose: chi_imu = kappa_r h_r ||log(R_pred^T R)||^2 +
// kappa_t h_t ||t - t_pred||^2, with h_r, h_t the mean rotational / translational information of
// the ICP term at the initial guess (trace / 3), so that kappa is scene-independent: ICP moves a
// disagreement with the IMU by 1 / (1 + kappa) per scan. Why: a sparse LiDAR (32 rings, 1 deg
// apart) samples every surface along rings, and point-to-point ICP pulls the new rings onto the
// map's, i.e. towards the previous pose; the IMU's motion over one scan is accurate to ~1e-4 rad
// and millimetres (docs/RESULTS.md).
struct MotionPrior {
  bool enabled = false;
  SE3 T_pred;  // predicted pose T^N_B at scan end
  double kappa_rotation = 0.0, kappa_translation = 0.0;
};

struct IcpOptions {
  double max_correspondence_distance = 1.0;
  double kernel_scale = 0.3;
  int max_iterations = 500;
  double convergence_criterion = 1e-4;
};

struct RegistrationResult {
  SE3 pose;
  int iterations = 0;
  bool converged = false;
  std::size_t correspondences = 0;  // at the last iteration
  double beta = 0.0;                // chi_icp at the initial guess (eq. 15)
  double chi_icp = 0.0;             // at the last linearisation
};

// Registers keypoints (base frame) to the map from initial_guess (T^N_B); left-perturbation
// updates T <- exp(dx) T. Deterministic (fixed-order TBB reduction).
RegistrationResult register_points(const std::vector<Eigen::Vector3d>& keypoints, const VoxelHashMap& map,
                                   const SE3& initial_guess, const IcpOptions& options,
                                   const GravityPrior& gravity = {}, const MotionPrior& prior = {});

// KISS-ICP's adaptive correspondence threshold: sigma is the RMS model error of the deviation
// between the predicted and the estimated motion. KISS-ICP counts a scan only when that deviation
// exceeds min_motion_th; with an IMU prediction it rarely does and sigma would stay at its
// initial value (2 m: a 6 m correspondence distance), so a scan counts when the platform's own
// motion exceeds min_motion_th, and sigma never drops below min_threshold.
class AdaptiveThreshold {
 public:
  AdaptiveThreshold(double initial_threshold, double min_motion_th, double max_range, double min_threshold = 0.0)
      : initial_threshold_(initial_threshold),
        min_motion_th_(min_motion_th),
        max_range_(max_range),
        min_threshold_(min_threshold) {}
  void update(const SE3& model_deviation, const SE3& motion);
  double threshold() const;

 private:
  double initial_threshold_, min_motion_th_, max_range_, min_threshold_;
  double model_sse_ = 0.0;
  int num_samples_ = 0;
};

}  // namespace sylva::odometry
