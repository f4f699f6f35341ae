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
                                   const GravityPrior& gravity = {});

// KISS-ICP's adaptive correspondence threshold: sigma from the deviation between the
// predicted and the estimated motion, counted only when the motion exceeds min_motion_th.
class AdaptiveThreshold {
 public:
  AdaptiveThreshold(double initial_threshold, double min_motion_th, double max_range)
      : initial_threshold_(initial_threshold), min_motion_th_(min_motion_th), max_range_(max_range) {}
  void update(const SE3& model_deviation);
  double threshold() const;

 private:
  double initial_threshold_, min_motion_th_, max_range_;
  double model_sse_ = 0.0;
  int num_samples_ = 0;
};

}  // namespace sylva::odometry
