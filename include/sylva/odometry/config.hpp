#pragma once
// Odometry settings (D4.4 §2), KISS-ICP defaults; one plain struct with a visit() for YAML.
#include <string>

namespace sylva::odometry {

struct OdometryConfig {
  // Local map and downsampling (D4.4 §2.2.2). 1.3 m: on 600-frame backpack-forest and ugv-trail
  // runs as accurate as 1.0 m (ATE within 2 mm) at 25 % fewer keypoints (docs/RESULTS.md);
  // KISS-ICP uses max_range / 100.
  double voxel_size = 1.3;
  int max_points_per_voxel = 20;
  double min_range = 0.5;   // m, in the LiDAR frame
  double max_range = 60.0;  // m, range filter and map pruning radius
  // Adaptive correspondence threshold (KISS-ICP).
  double initial_threshold = 2.0;
  double min_motion_th = 0.1;
  double min_threshold = 0.1;  // m, floor of sigma (AdaptiveThreshold)
  // Gauss-Newton (eq. 16).
  int max_num_iterations = 500;
  double convergence_criterion = 5e-4;  // KISS-ICP: 1e-4; with the IMU prior 5e-4 halves the iterations, same poses to 1 mm
  bool deskew = true;
  // IMU: motion model prediction and deskew (eq. 1-10), gravity term (eq. 13-15).
  // use_imu = false is plain LiDAR odometry: constant velocity, no gravity term.
  bool use_imu = true;
  bool gravity_regularisation = true;
  double gravity = 9.81;           // |g^N|, g^N = (0, 0, -gravity)
  // Factor on the 1 / beta of eq. 14; 1 is D4.4 as written. chi_ori is in (m/s^2)^2 against
  // chi_icp in m^2, and platform accelerations then tilt the estimate (measured: 0.6 m error on
  // a 5 m ugv-trail run); 1 / g^2 makes chi_ori an angle^2 (radians), the default.
  double gravity_weight = 1.0 / (9.81 * 9.81);
  // Eq. 13 assumes the accelerometer measures gravity only; the term is skipped for a scan whose
  // motion-model kinematic acceleration |a_*| (eq. 1, predicted orientation) exceeds this.
  double gravity_max_kinematic_acc = 0.1;
  // "average": one mean rate and acceleration per scan (D4.4 §2.2.1 as written); "samples": every
  // IMU sample integrated (make_motion_model_from_samples) for the prediction and the deskew.
  std::string imu_integration = "samples";
  // MotionPrior (registration.hpp): ICP corrects 1 / (1 + kappa) of a disagreement with the IMU
  // prediction per scan; 0 = D4.4 as written (the IMU only predicts and deskews).
  double prior_kappa_rotation = 10.0;
  double prior_kappa_translation = 0.0;
  double gyro_bias_gain = 0.05;  // per scan, online gyro bias from the ICP corrections (0: off)
  // VelocityFilter (velocity_filter.hpp): unmodelled acceleration and ICP position noise.
  double velocity_accel_noise = 0.3;    // m/s^2/sqrt(Hz)
  double velocity_position_noise = 0.01;  // m
  // LiDAR only (use_imu = false, or across an IMU gap; LidarInertialOdometry::refine_lidar_only):
  // a coarse registration on keypoints thinned by coarse_keypoint_factor, then this many times a
  // deskew with the registered rotation rate and a registration with sigma <= fine_threshold, on
  // keypoints thinned by refine_keypoint_factor but the last (0: KISS-ICP's single registration).
  // docs/RESULTS.md "Odometry".
  int lidar_only_deskew_iterations = 2;
  double coarse_keypoint_factor = 4.0;
  double refine_keypoint_factor = 2.0;
  double fine_threshold = 0.2;       // m
  double map_update_distance = 0.5;  // m; LiDAR only: the map takes a scan after this much motion
  double map_update_angle = 0.1;     // rad, or this much turning (map_update_due)
  // Degeneracy (degeneracy.hpp, issue 24): the point-to-plane Hessian at the registered pose; a frame
  // whose weakest translation eigenvalue is below degeneracy_min_translation_ratio of the strongest
  // is degenerate, and with degeneracy_hold the motion prior keeps the estimate along that direction.
  bool degeneracy_check = true;
  double degeneracy_min_translation_ratio = 0.05;
  double degeneracy_min_rotation_ratio = 0.0;  // 0: rotation reported, never flagged
  bool degeneracy_hold = true;
  double max_imu_gap_s = 0.05;     // a larger gap between samples falls back to constant velocity
  // Standstill initialisation: roll/pitch from the mean specific force, gyro bias from the mean rate.
  bool estimate_gyro_bias = true;
  double standstill_gyro_th = 0.05;  // rad/s, max |mean gyro| to call the start a standstill
  double standstill_acc_th = 0.3;    // m/s^2, max | |mean acc| - g |

  template <class V>
  void visit(V& v) {
    v("voxel_size", voxel_size); v("max_points_per_voxel", max_points_per_voxel);
    v("min_range", min_range); v("max_range", max_range);
    v("initial_threshold", initial_threshold); v("min_motion_th", min_motion_th); v("min_threshold", min_threshold);
    v("max_num_iterations", max_num_iterations); v("convergence_criterion", convergence_criterion);
    v("deskew", deskew); v("use_imu", use_imu); v("gravity_regularisation", gravity_regularisation);
    v("gravity", gravity); v("gravity_weight", gravity_weight);
    v("gravity_max_kinematic_acc", gravity_max_kinematic_acc); v("imu_integration", imu_integration); v("prior_kappa_rotation", prior_kappa_rotation);
    v("prior_kappa_translation", prior_kappa_translation);
    v("gyro_bias_gain", gyro_bias_gain); v("velocity_accel_noise", velocity_accel_noise);
    v("velocity_position_noise", velocity_position_noise); v("lidar_only_deskew_iterations", lidar_only_deskew_iterations); v("coarse_keypoint_factor", coarse_keypoint_factor);
    v("refine_keypoint_factor", refine_keypoint_factor); v("fine_threshold", fine_threshold);
    v("map_update_distance", map_update_distance); v("map_update_angle", map_update_angle);
    v("degeneracy_check", degeneracy_check);
    v("degeneracy_min_translation_ratio", degeneracy_min_translation_ratio);
    v("degeneracy_min_rotation_ratio", degeneracy_min_rotation_ratio); v("degeneracy_hold", degeneracy_hold);
    v("max_imu_gap_s", max_imu_gap_s); v("estimate_gyro_bias", estimate_gyro_bias);
    v("standstill_gyro_th", standstill_gyro_th); v("standstill_acc_th", standstill_acc_th);
  }
};

}  // namespace sylva::odometry
