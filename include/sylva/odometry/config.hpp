#pragma once
// Odometry settings (D4.4 §2), KISS-ICP defaults; one plain struct with a visit() for YAML.
namespace sylva::odometry {

struct OdometryConfig {
  // Local map and downsampling (D4.4 §2.2.2). 0.5 m suits 10 Hz forest scans
  // (KISS-ICP's max_range / 100 is too coarse under canopy).
  // 1.0 m: on backpack-forest (60 and 300 frames) as accurate as 0.5 m at half the time
  // (docs/RESULTS.md); KISS-ICP uses max_range / 100.
  double voxel_size = 1.0;
  int max_points_per_voxel = 20;
  double min_range = 0.5;   // m, in the LiDAR frame
  double max_range = 60.0;  // m, range filter and map pruning radius
  // Adaptive correspondence threshold (KISS-ICP).
  double initial_threshold = 2.0;
  double min_motion_th = 0.1;
  // Gauss-Newton (eq. 16).
  int max_num_iterations = 500;
  double convergence_criterion = 1e-4;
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
  double max_imu_gap_s = 0.05;     // a larger gap between samples falls back to constant velocity
  // Standstill initialisation: roll/pitch from the mean specific force, gyro bias from the mean rate.
  bool estimate_gyro_bias = true;
  double standstill_gyro_th = 0.05;  // rad/s, max |mean gyro| to call the start a standstill
  double standstill_acc_th = 0.3;    // m/s^2, max | |mean acc| - g |

  template <class V>
  void visit(V& v) {
    v("voxel_size", voxel_size); v("max_points_per_voxel", max_points_per_voxel);
    v("min_range", min_range); v("max_range", max_range);
    v("initial_threshold", initial_threshold); v("min_motion_th", min_motion_th);
    v("max_num_iterations", max_num_iterations); v("convergence_criterion", convergence_criterion);
    v("deskew", deskew); v("use_imu", use_imu); v("gravity_regularisation", gravity_regularisation);
    v("gravity", gravity); v("gravity_weight", gravity_weight);
    v("gravity_max_kinematic_acc", gravity_max_kinematic_acc); v("max_imu_gap_s", max_imu_gap_s); v("estimate_gyro_bias", estimate_gyro_bias);
    v("standstill_gyro_th", standstill_gyro_th); v("standstill_acc_th", standstill_acc_th);
  }
};

}  // namespace sylva::odometry
