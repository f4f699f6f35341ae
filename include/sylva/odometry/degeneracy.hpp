#pragma once
// Degeneracy of a registration (issue 24; Zhang, Kaess & Singh, "On degeneracy of optimization-based
// state estimation problems", ICRA 2016, and X-ICP): where the scene constrains the pose. D4.4's
// ICP is point-to-point, whose Gauss-Newton Hessian (eq. 16) is the identity in translation
// whatever the scene: a point on a featureless bank matches its nearest map point and slides. The
// constraint a surface gives is along its normal, so the assessment linearises point-to-plane
// residuals n^T (T q - m) at the registered pose, with normals from the local map around each
// correspondence, and reads the eigenvalues of that Hessian.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/lie.hpp"
#include "sylva/odometry/voxel_hash_map.hpp"

namespace sylva::odometry {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct DegeneracyOptions {
  bool enabled = true;
  // Degenerate when the weakest eigenvalue of the translation (rotation) block is below this
  // fraction of the strongest. Chosen from measurements (docs/RESULTS.md "Degeneracy").
  double min_translation_ratio = 0.05;
  double min_rotation_ratio = 0.0;  // 0: rotation reported, never flagged
  std::size_t max_samples = 1500;  // keypoints linearised (evenly strided), bounds the cost
  double max_planarity = 0.3;      // a normal counts when lambda_0 <= max_planarity * lambda_1
};

struct Degeneracy {
  bool assessed = false;        // enough planar correspondences to say anything
  bool degenerate = false;      // translation or rotation below its ratio
  std::size_t planes = 0;       // correspondences with a normal
  // Eigenvalues ascending, per correspondence: translation block sum_i n n^T / N (trace 1), rotation
  // block about the sensor origin in m^2. The weak directions are unit vectors in the map frame.
  Eigen::Vector3d translation_eigenvalues = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_eigenvalues = Eigen::Vector3d::Zero();
  Eigen::Vector3d weak_translation = Eigen::Vector3d::UnitX();
  Eigen::Vector3d weak_rotation = Eigen::Vector3d::UnitZ();
  bool translation_degenerate = false, rotation_degenerate = false;
  // Pose covariance, [rho; phi] (left perturbation about the sensor origin, map axes; the ROS
  // Odometry order x y z rx ry rz): sigma^2 H^-1, H's eigenvalues floored so that a degenerate
  // direction gets a large, finite variance. Zero where not assessed (the first scan defines the frame).
  Matrix6d covariance = Matrix6d::Zero();
  double translation_ratio() const { return translation_eigenvalues[2] > 0 ? translation_eigenvalues[0] / translation_eigenvalues[2] : 0.0; }
  double rotation_ratio() const { return rotation_eigenvalues[2] > 0 ? rotation_eigenvalues[0] / rotation_eigenvalues[2] : 0.0; }
};

// keypoints: base frame; pose: the registered T^N_B; origin: the sensor position in the map frame
// (the rotation block's centre); max_distance: the registration's correspondence distance.
Degeneracy assess_degeneracy(const std::vector<Eigen::Vector3d>& keypoints, const VoxelHashMap& map, const SE3& pose,
                             const Eigen::Vector3d& origin, double max_distance, const DegeneracyOptions& options);

// The registered pose with the motion prior's translation (rotation) kept along the weak direction:
// Zhang 2016's solution remapping, LOAM's degeneracy factor.
SE3 hold_degenerate_directions(const SE3& registered, const SE3& predicted, const Degeneracy& d);

}  // namespace sylva::odometry
