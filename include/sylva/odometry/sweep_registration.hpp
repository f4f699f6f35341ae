#pragma once
// LiDAR-only registration of one sweep with its motion (issue 26): the poses at the sweep's start
// and end are both estimated, every point placed by se(3) interpolation between them (the D4.4 §3
// re-deskew model, eq. 10), point-to-point with the Geman-McClure kernel (eq. 11-12), Gauss-Newton
// on the 12 parameters (eq. 16). This is CT-ICP's elastic formulation [Dellenbach et al., ICRA 2022]
// with its location-consistency term: the start pose is pulled to the previous sweep's end.
//
// Why not rigid ICP on a deskewed scan: a walking sensor changes its yaw rate by up to 0.25 rad/s
// from one sweep to the next (gait sway, look-arounds), so the constant-velocity deskew from the
// previous motion bends the scan by up to 1.4 deg; deskewing again with the registered motion and
// the start tied to the previous end feeds that end's error back with gain -1 (it diverged while
// standing still). docs/RESULTS.md "LiDAR-only odometry".
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/lie.hpp"
#include "sylva/odometry/registration.hpp"
#include "sylva/odometry/voxel_hash_map.hpp"

namespace sylva::odometry {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

// One sweep: the points as measured (base frame at their own time) and their place in the sweep,
// alpha_i = (t_i - t_start) / (t_end - t_start) in [0, 1] (runs of equal alpha share a transform).
struct Sweep {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> alpha;
  // The points in the navigation frame for start / end poses T_s, T_e:
  // T_s exp(alpha_i log(T_s^-1 T_e)) p_i.
  std::vector<Eigen::Vector3d> place(const SE3& T_start, const SE3& T_end) const;
  // The points deskewed to the end pose (base frame at t_end).
  std::vector<Eigen::Vector3d> deskewed(const SE3& T_start, const SE3& T_end) const;
};

struct SweepPrior {
  SE3 T_start;                  // the previous sweep's end pose
  double kappa_rotation = 1.0;  // weights, in units of the ICP's mean information (MotionPrior)
  double kappa_translation = 1.0;
};

struct SweepResult {
  SE3 start, end;
  int iterations = 0;
  bool converged = false;
  std::size_t correspondences = 0;  // at the last iteration
  double chi_icp = 0.0;             // mean squared residual at the last linearisation (eq. 12)
  // Rigid ICP information sum_i w_i J_i^T J_i at the last linearisation (J = [I, -[w_i]x], dx =
  // [rho; phi]), not normalised: the degeneracy analysis reads its eigenvalues.
  Matrix6d hessian = Matrix6d::Zero();
};

SweepResult register_sweep(const Sweep& sweep, const VoxelHashMap& map, const SE3& start_guess, const SE3& end_guess,
                           const IcpOptions& options, const SweepPrior& prior);

}  // namespace sylva::odometry
