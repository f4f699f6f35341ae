// Image-LiDAR fusion (Overcoming Nature §IV-A): analytic projection, the angle test, occlusion,
// confidence rejection, and agreement with the simulator's point labels on ugv-trail.
#include <cmath>
#include <cstdio>
#include <map>
#include <algorithm>
#include <functional>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "sylva/core/classes.hpp"
#include "sylva/core/error.hpp"
#include "sylva/fusion/fusion.hpp"
#include "sylva/fusion/sequence_input.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/sim/sequence.hpp"
#include "sylva_testing.hpp"

using namespace sylva;
using namespace sylva::fusion;
using Eigen::Vector3d;

namespace {

CameraModel small_camera() {
  CameraModel c;
  c.width = 200, c.height = 100, c.fx = 100, c.fy = 110, c.cx = 99.5, c.cy = 49.5;
  return c;
}

Segmentation uniform(const CameraModel& c, std::uint8_t label, float conf = 1.0f) {
  Segmentation s;
  s.width = c.width, s.height = c.height;
  s.label.assign(std::size_t(c.width) * c.height, label);
  s.confidence.assign(s.label.size(), conf);
  return s;
}

// Ground-truth base pose at t: geodesic between the IMU-rate samples around it.
std::function<SE3(double)> gt_pose(const io::Trajectory& gt) {
  return [&gt](double t) {
    const std::size_t j = std::size_t(std::upper_bound(gt.stamps.begin(), gt.stamps.end(), t) - gt.stamps.begin());
    if (j == 0 || j == gt.size()) return gt.poses[j == 0 ? 0 : j - 1];
    return interpolate(gt.poses[j - 1], gt.poses[j], (t - gt.stamps[j - 1]) / (gt.stamps[j] - gt.stamps[j - 1]));
  };
}

PointCloud cloud(const std::vector<Vector3d>& pts) {
  PointCloud c;
  c.xyz = pts;
  return c;
}

}  // namespace

TEST(Projection, PinholeByHand) {
  const CameraModel c = small_camera();
  const auto uv = project(c, Vector3d(1.0, -0.5, 4.0));
  ASSERT_TRUE(uv);
  EXPECT_NEAR(uv->x(), 100 * 0.25 + 99.5, 1e-12);
  EXPECT_NEAR(uv->y(), 110 * -0.125 + 49.5, 1e-12);
  EXPECT_FALSE(project(c, Vector3d(1, 1, -2)));
  EXPECT_FALSE(project(c, Vector3d(1, 1, 0)));
}

TEST(Projection, PlumbBobEqualsOpenCv) {
  CameraModel c = small_camera();
  c.distortion = {-0.134313, -0.025905, 0.002181, 0.00084, 0.01};  // RELLIS-3D's + a k3
  const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  const std::vector<double> D(c.distortion.begin(), c.distortion.end());
  std::vector<cv::Point3d> obj;
  for (double x = -0.8; x <= 0.8; x += 0.2)
    for (double y = -0.5; y <= 0.5; y += 0.25) obj.emplace_back(x * 3.0, y * 3.0, 3.0);
  std::vector<cv::Point2d> ref;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, ref);
  for (std::size_t i = 0; i < obj.size(); ++i) {
    const auto uv = project(c, Vector3d(obj[i].x, obj[i].y, obj[i].z));
    ASSERT_TRUE(uv);
    EXPECT_NEAR(uv->x(), ref[i].x, 1e-9);
    EXPECT_NEAR(uv->y(), ref[i].y, 1e-9);
  }
}

TEST(Fusion, AngleTestAndExtrinsic) {
  // A big image so that only the angle test rejects: half fov 30 deg horizontal, 20 deg vertical.
  CameraModel c;
  c.width = 2000, c.height = 2000, c.fx = c.fy = 100, c.cx = c.cy = 999.5;
  FusionConfig cfg;
  cfg.half_fov_horizontal_deg = 30, cfg.half_fov_vertical_deg = 20, cfg.occlusion = false;
  const double d = M_PI / 180.0;
  // LiDAR frame x forward, y left, z up; camera optical z = x_lidar, x = -y_lidar, y = -z_lidar.
  const SE3 T_cam_lidar(SO3::from_matrix((Eigen::Matrix3d() << 0, -1, 0, 0, 0, -1, 1, 0, 0).finished()),
                        Vector3d(0, 0, 0));
  const PointCloud scan = cloud({
      {10, -10 * std::tan(29.5 * d), 0},  // 29.5 deg right: in
      {10, -10 * std::tan(30.5 * d), 0},  // 30.5 deg right: out
      {10, 10 * std::tan(29.5 * d), 0},   // left: in
      {10, 0, 10 * std::tan(19.5 * d)},   // 19.5 deg up: in
      {10, 0, -10 * std::tan(20.5 * d)},  // 20.5 deg down: out
      {-10, 0, 0},                        // behind
  });
  const Segmentation seg = uniform(c, id(SemanticClass::Grass), 0.9f);
  FusionStats st;
  const PointCloud out = fuse(scan, T_cam_lidar, c, seg, cfg, &st);
  ASSERT_EQ(out.size(), scan.size());
  const std::vector<std::uint16_t> want = {2, 0, 2, 2, 0, 0};
  EXPECT_EQ(out.label, want);
  EXPECT_NEAR(out.extra("confidence")->values[0], 0.9, 1e-6);
  EXPECT_EQ(out.extra("confidence")->values[1], 0.0);
  EXPECT_EQ(st.projected_points, 3u);
  EXPECT_EQ(st.in_fov, 3u);
  EXPECT_FALSE(st.label_agreement);  // the input has no labels
}

TEST(Fusion, PixelBoundsAndClassPerPixel) {
  const CameraModel c = small_camera();
  Segmentation seg = uniform(c, id(SemanticClass::Ground));
  for (int v = 0; v < c.height; ++v)
    for (int u = 150; u < c.width; ++u) seg.label[std::size_t(v) * c.width + u] = id(SemanticClass::Stem);
  FusionConfig cfg;
  cfg.occlusion = false;
  // Camera-frame points (identity extrinsic): u = 100 x / z + 99.5.
  const PointCloud scan = cloud({{0.0, 0, 5}, {0.51 * 5, 0, 5}, {0.495 * 5, 0, 5}, {-1.0 * 5, 0, 5}, {1.01 * 5, 0, 5}});
  const PointCloud out = fuse(scan, SE3(), c, seg, cfg);
  // u = 99.5 (-> 100, ground), 150.5 (-> 151, stem), 149 (ground), -0.5 (-> 0: ground),
  // 200.5 (off the image).
  const std::vector<std::uint16_t> want = {1, 4, 1, 1, 0};
  EXPECT_EQ(out.label, want);
}

TEST(Fusion, ConfidenceThresholdAndSky) {
  const CameraModel c = small_camera();
  FusionConfig cfg;
  cfg.occlusion = false;
  const PointCloud scan = cloud({{0, 0, 5}});
  EXPECT_EQ(fuse(scan, SE3(), c, uniform(c, 3, 0.49f), cfg).label[0], 0);
  EXPECT_EQ(fuse(scan, SE3(), c, uniform(c, 3, 0.51f), cfg).label[0], 3);
  EXPECT_EQ(fuse(scan, SE3(), c, uniform(c, id(SemanticClass::Sky)), cfg).label[0], 0);
  cfg.reject_sky = false;
  EXPECT_EQ(fuse(scan, SE3(), c, uniform(c, id(SemanticClass::Sky)), cfg).label[0], 9);
  // Two cameras: the more confident wins.
  const Segmentation a = uniform(c, 3, 0.6f), b = uniform(c, 5, 0.8f);
  const CameraView views[] = {{SE3(), c, &a}, {SE3(), c, &b}};
  const PointCloud out = fuse(scan, views, cfg);
  EXPECT_EQ(out.label[0], 5);
  EXPECT_NEAR(out.extra("confidence")->values[0], 0.8, 1e-6);
}

TEST(Fusion, PointBehindATrunkTakesNoClass) {
  // A trunk (stem pixels and LiDAR returns at 5 m, 0.6 m wide) in front of ground at 10 m, seen by
  // a scan pattern of 0.35 deg x 0.7 deg. The LiDAR sits 0.4 m to the side of the camera, so
  // it sees ground that the camera sees covered by the trunk.
  CameraModel c;
  c.width = 640, c.height = 400, c.fx = c.fy = 400, c.cx = 319.5, c.cy = 199.5;
  const SE3 T_cam_lidar(SO3(), Vector3d(0.4, 0, 0));  // lidar at x = +0.4 in the camera frame
  const double d = M_PI / 180.0;
  PointCloud scan;
  std::vector<std::uint16_t> truth;
  Segmentation seg = uniform(c, id(SemanticClass::Ground));
  // Camera image: trunk pixels where the camera ray meets the trunk plane |x| <= 0.3 at z = 5.
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u)
      if (std::abs((u - c.cx) / c.fx * 5.0) <= 0.3) seg.label[std::size_t(v) * c.width + u] = id(SemanticClass::Stem);
  for (double el = -10; el <= 10; el += 0.7)
    for (double az = -15; az <= 15; az += 0.35) {
      // LiDAR ray in the camera-aligned LiDAR frame; hits the trunk plane first if within it.
      const Vector3d dir(std::tan(az * d), std::tan(el * d), 1.0);
      const Vector3d on_trunk = dir * 5.0;  // lidar frame
      const bool trunk = std::abs(on_trunk.x() + 0.4) <= 0.3;
      scan.xyz.push_back(trunk ? on_trunk : Vector3d(dir * 10.0));
      truth.push_back(trunk ? id(SemanticClass::Stem) : id(SemanticClass::Ground));
    }
  scan.label = truth;
  FusionConfig cfg;
  cfg.cover_horizontal_deg = 0.7, cfg.cover_vertical_deg = 0.7;
  FusionStats with, without;
  fuse(scan, T_cam_lidar, c, seg, cfg, &with);
  cfg.occlusion = false;
  const PointCloud naive = fuse(scan, T_cam_lidar, c, seg, cfg, &without);
  // Without the occlusion test, ground points behind the trunk take the stem class.
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) wrong += naive.label[i] == 4 && truth[i] == 1;
  EXPECT_GT(wrong, 100u);
  ASSERT_TRUE(with.label_agreement && without.label_agreement);
  EXPECT_LT(*without.label_agreement, 0.95);
  EXPECT_GT(*with.label_agreement, 0.995);
  EXPECT_GE(with.occluded, wrong * 9 / 10);
  // Ground beside the trunk stays: few points lost beyond those hidden.
  EXPECT_GT(with.projected_points, without.projected_points - wrong - wrong / 5);
}

TEST(Fusion, SizeMismatchIsAnError) {
  const CameraModel c = small_camera();
  Segmentation s = uniform(c, 1);
  s.width = 10;
  EXPECT_THROW(fuse(cloud({{0, 0, 1}}), SE3(), c, s, {}), Error);
  CameraModel bad = c;
  bad.fx = 0;
  EXPECT_THROW(fuse(cloud({{0, 0, 1}}), SE3(), bad, uniform(c, 1), {}), Error);
}

TEST(Fusion, AtTimeMovesPointsToTheImageTime) {
  // LiDAR moving at 2 m/s along x: a point seen at t = 0.1 at x = 5 is at x = 5 + 0.2 - 0.3 ... in the
  // frame at t = 0.15: p = T(0.15)^-1 T(0.1) p = p + (0.1 - 0.15) * 2 along x.
  PointCloud scan = cloud({{5, 0, 0}, {5, 1, 0}});
  scan.stamp = 0.1;
  scan.time = {0.0f, 0.05f};
  const auto T = [](double t) { return SE3(SO3(), Vector3d(2.0 * t, 0, 0)); };
  const PointCloud out = at_time(scan, T, 0.15);
  EXPECT_NEAR(out.xyz[0].x(), 5.0 - 0.1, 1e-3);
  EXPECT_NEAR(out.xyz[1].x(), 5.0, 1e-3);
  EXPECT_NEAR(out.xyz[1].y(), 1.0, 1e-12);
}

// The acceptance check: simulated ugv-trail (OS1-64, camera), ground-truth segmentation.
class SimulatedTrail : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new sylva::testing::TempDir();
    sim::SimulateOptions o;
    o.preset = "ugv-trail", o.frames = 4, o.seed = 7, o.camera = true, o.out = dir_->file("seq");
    sim::simulate_sequence(o);
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string seq() { return dir_->file("seq"); }
  static sylva::testing::TempDir* dir_;
};
sylva::testing::TempDir* SimulatedTrail::dir_ = nullptr;

TEST_F(SimulatedTrail, GroundTruthAgreesWithPointLabels) {
  const io::SequenceMeta meta = io::read_sequence_meta(seq());
  const io::Trajectory gt = io::read_tum(seq() + "/gt/poses_imu.tum");
  const auto pose = gt_pose(gt);
  const std::vector<double> times = read_camera_times(seq());
  ASSERT_EQ(times.size(), 4u);
  std::size_t projected = 0, agree_n = 0, naive_n = 0, naive_agree = 0, stem_wrong = 0, stem_wrong_naive = 0;
  double agree = 0, naive_sum = 0;
  for (int k = 0; k < 4; ++k) {
    const SequenceFrame f = load_sequence_frame(seq(), meta, k, times, pose);
    ASSERT_TRUE(f.scan.has_label());
    const Segmentation seg = segment_ground_truth(f.images.label_image);
    FusionConfig cfg;
    FusionStats st, nst;
    const PointCloud out = fuse(f.scan, f.T_camera_lidar, f.camera, seg, cfg, &st);
    cfg.occlusion = false;
    const PointCloud naive = fuse(f.scan, f.T_camera_lidar, f.camera, seg, cfg, &nst);
    ASSERT_TRUE(st.label_agreement);
    projected += st.projected_points;
    agree += *st.label_agreement * double(st.agreement_points), agree_n += st.agreement_points;
    naive_sum += *nst.label_agreement * double(nst.agreement_points), naive_n += nst.agreement_points;
    for (std::size_t i = 0; i < out.size(); ++i) {
      stem_wrong += out.label[i] == 4 && f.scan.label[i] != 4;
      stem_wrong_naive += naive.label[i] == 4 && f.scan.label[i] != 4;
    }
  }
  const double a = agree / double(agree_n), na = naive_sum / double(naive_n);
  std::printf("ugv-trail, 4 frames: %zu projected points, agreement %.4f (no occlusion test: %.4f); "
              "non-stem points labelled stem %zu (no occlusion test: %zu)\n",
              projected, a, na, stem_wrong, stem_wrong_naive);
  (void)naive_agree;
  EXPECT_GT(projected, 4u * 3000u);
  EXPECT_GE(a, 0.97);             // issue 8 acceptance
  EXPECT_GT(a, na);               // occlusion handled
  EXPECT_LT(stem_wrong, stem_wrong_naive);
}

TEST_F(SimulatedTrail, NoisySegmentationIsFilteredByConfidence) {
  const io::SequenceMeta meta = io::read_sequence_meta(seq());
  const std::vector<double> times = read_camera_times(seq());
  const io::Trajectory gt = io::read_tum(seq() + "/gt/poses_imu.tum");
  const SequenceFrame f =
      load_sequence_frame(seq(), meta, 1, times, gt_pose(gt));
  NoiseConfig noise;
  noise.flip_probability = 0.1, noise.border_px = 2;
  const Segmentation seg = segment_ground_truth(f.images.label_image, noise);
  FusionConfig cfg;
  cfg.footprint_deg = 0.0;  // the pixel under the point only: the confidence alone filters
  FusionStats kept, all;
  fuse(f.scan, f.T_camera_lidar, f.camera, seg, cfg, &kept);
  cfg.min_confidence = 0.0;
  fuse(f.scan, f.T_camera_lidar, f.camera, seg, cfg, &all);
  std::printf("10%% flips + 2 px borders: agreement %.4f with the confidence threshold, %.4f without\n",
              *kept.label_agreement, *all.label_agreement);
  EXPECT_LT(*all.label_agreement, 0.85);  // the flips are there ...
  EXPECT_GE(*kept.label_agreement, 0.98); // ... and rejected with the border pixels
  EXPECT_LT(kept.projected_points, all.projected_points);
}
