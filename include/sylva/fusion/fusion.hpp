#pragma once
// Image-LiDAR semantic fusion (Overcoming Nature §IV-A, §V-B): LiDAR points into the camera
// frame, field-of-view rejection by the horizontal and vertical angles, pinhole projection with
// plumb-bob distortion, occlusion test, per-point class + confidence from the segmentation,
// rejection below a confidence threshold. The grid stage calls fuse() once per frame.
//
//   fusion::FusionStats stats;
//   PointCloud sem = fusion::fuse(scan, T_camera_lidar, camera, segmentation, config, &stats);
//   // sem: every input point in input order; label = sylva class (0 = not projected),
//   // extra "confidence" (0 when not projected).
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/fusion/segmentation.hpp"

namespace sylva::fusion {

// Pinhole camera, optical frame z forward, x right, y down; pixel (u, v) has its centre at
// (u, v) (OpenCV). distortion = plumb-bob k1 k2 p1 p2 k3 (OpenCV / ROS camera_info order).
struct CameraModel {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 5> distortion = {0, 0, 0, 0, 0};
  template <class V>
  void visit(V& v) {
    v("width", width); v("height", height); v("fx", fx); v("fy", fy); v("cx", cx); v("cy", cy);
    v("distortion", distortion);
  }
};
// Throws sylva::Error unless width, height, fx, fy are positive.
void check_camera(const CameraModel& camera);

struct FusionConfig {
  // Half fields of view (deg) for the §IV-A angle test; <= 0: from the intrinsics and image size.
  double half_fov_horizontal_deg = 0.0, half_fov_vertical_deg = 0.0;
  double min_depth = 0.3;            // m in front of the camera
  double max_range = 100.0;          // m from the camera
  double min_confidence = 0.5;       // §IV-A: points with low semantic confidence are rejected
  bool reject_sky = true;            // a LiDAR return cannot be sky: such points are misprojections
  // The beam footprint (full divergence angle; OS1: 0.18 deg FWHM) must see one class: a return
  // whose footprint straddles a class border takes no class. 0: the pixel under the point only.
  double footprint_deg = 0.18;
  // Occlusion: every projected point covers a rectangle of the image (its share of the scan
  // pattern); a point farther than the nearest cover of its pixel by more than the tolerance is
  // hidden from the camera (behind a trunk) and takes no class. Defaults: an OS1-64 / OS1-128
  // (1024 columns: 0.35 deg; 64 beams over 45 deg: 0.7 deg).
  bool occlusion = true;
  double cover_horizontal_deg = 0.7;  // full width: +-1 column
  double cover_vertical_deg = 0.7;    // full height: +-half a beam gap
  double occlusion_tolerance_m = 0.3;
  double occlusion_tolerance_rel = 0.1;
  template <class V>
  void visit(V& v) {
    v("half_fov_horizontal_deg", half_fov_horizontal_deg); v("half_fov_vertical_deg", half_fov_vertical_deg);
    v("min_depth", min_depth); v("max_range", max_range); v("min_confidence", min_confidence);
    v("reject_sky", reject_sky); v("footprint_deg", footprint_deg); v("occlusion", occlusion); v("cover_horizontal_deg", cover_horizontal_deg);
    v("cover_vertical_deg", cover_vertical_deg); v("occlusion_tolerance_m", occlusion_tolerance_m);
    v("occlusion_tolerance_rel", occlusion_tolerance_rel);
  }
};

struct FusionStats {
  std::size_t input_points = 0;
  std::size_t in_fov = 0;            // passed the angle test and landed on the image
  std::size_t occluded = 0;
  std::size_t low_confidence = 0;    // below min_confidence, or sky / unknown pixels
  std::size_t projected_points = 0;  // got a class (report.json "fusion.projected_points")
  // Fraction of projected points whose fused class equals the input scan's label (the
  // simulator's point labels); nullopt when the input has no labels or nothing projected.
  std::optional<double> label_agreement;
  std::size_t agreement_points = 0;  // projected points that had an input label
};

// A point in the camera frame -> pixel (u, v) with plumb-bob distortion; nullopt when it is not
// in front of the camera (z <= 0). No bounds check.
std::optional<Eigen::Vector2d> project(const CameraModel& camera, const Eigen::Vector3d& p_cam);

// One camera for fuse(): its pose relative to the scan's frame and its segmentation.
struct CameraView {
  SE3 T_camera_lidar;  // p_cam = T_camera_lidar * p_lidar (§IV-A)
  CameraModel camera;
  const Segmentation* segmentation = nullptr;  // same size as the camera image
};

// The scan with label (sylva class, 0 = not projected) and extra "confidence" (0 = not
// projected) for every input point, in input order; all other fields kept. With several cameras
// a point takes the class of the most confident camera that sees it. Several LiDARs: transform
// each scan into one frame (sylva::transformed), concatenate, and pass T_camera_<that frame>.
PointCloud fuse(const PointCloud& scan, std::span<const CameraView> cameras, const FusionConfig& config,
                FusionStats* stats = nullptr);
PointCloud fuse(const PointCloud& scan, const SE3& T_camera_lidar, const CameraModel& camera,
                const Segmentation& segmentation, const FusionConfig& config, FusionStats* stats = nullptr);

// Points taken at the image time (§IV-A: "deskewed"): each point i (time scan.time[i] after
// scan.stamp) is moved into the LiDAR frame at t_image, p = T_world_lidar(t_image)^-1
// T_world_lidar(t_i) p_i. A scan without times is returned unchanged. Absolute times.
PointCloud at_time(const PointCloud& scan, const std::function<SE3(double)>& T_world_lidar, double t_image);

// The projection image for calibration checking (§V-B): the points drawn as small discs on a
// copy of the image (RGB, or gray expanded), coloured by range (near red -> far blue) or by the
// fused class (fused.label, sylva colours); points that did not project are not drawn.
enum class OverlayColour { Range, Class };
io::Image8 overlay(const io::Image8& image, const PointCloud& scan, const SE3& T_camera_lidar,
                   const CameraModel& camera, OverlayColour colour, const PointCloud* fused = nullptr,
                   int radius_px = 2);

// sylva class colours (RGB) for overlays and class images.
std::array<std::uint8_t, 3> class_colour(std::uint16_t sylva_class);

}  // namespace sylva::fusion
