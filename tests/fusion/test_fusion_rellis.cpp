// The real RELLIS-3D frame 000104 (Ouster OS1-64 + Basler camera + human label image): points
// projected, fused class histogram, overlay; the stored os1 <-> camera transform is inverted.
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "sylva/core/classes.hpp"
#include "sylva/fusion/calibration.hpp"
#include "sylva/fusion/fusion.hpp"
#include "sylva/fusion/segmentation.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/image.hpp"
#include "sylva_testing.hpp"

using namespace sylva;
using namespace sylva::fusion;

namespace {

// Plumb-bob coefficients of the RELLIS-3D camera (unmannedlab/RELLIS-3D utils/lidar2img.ipynb).
constexpr std::array<double, 5> kRellisDistortion = {-0.134313, -0.025905, 0.002181, 0.00084, 0.0};

struct Rellis {
  PointCloud scan;
  CameraModel camera;
  SE3 T_camera_lidar;
  io::Image8 rgb, labels;
};

Rellis load() {
  const std::string d = sylva::testing::data("rellis3d").string();
  Rellis r;
  PointCloud raw = io::read_cloud(d + "/000104.bin").cloud;
  std::vector<bool> keep(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) keep[i] = raw.xyz[i].norm() > 1e-6;  // no-returns are zeros
  r.scan = select(raw, keep);
  r.camera = read_intrinsics(d + "/camera_info.txt");
  r.camera.distortion = kRellisDistortion;
  r.rgb = read_image(d + "/frame000104-1581624663_149.jpg");
  r.labels = read_image(d + "/frame000104-1581624663_149.png", true);
  r.camera.width = r.rgb.width, r.camera.height = r.rgb.height;
  r.T_camera_lidar = read_transform(d + "/transforms.yaml").inverse();  // data/README: use the inverse
  return r;
}

}  // namespace

TEST(Rellis, FusedFrame) {
  SYLVA_REQUIRE_DATA("rellis3d/000104.bin");
  const Rellis r = load();
  ASSERT_EQ(r.rgb.width, 1920);
  ASSERT_EQ(r.labels.width, 1920);
  const ClassMap map = load_class_map(std::string(SYLVA_SOURCE_DIR) + "/data/classes/rellis3d.yaml");
  const Segmentation seg = segment_files(r.labels, {}, &map);
  FusionStats st;
  const PointCloud out = fuse(r.scan, r.T_camera_lidar, r.camera, seg, FusionConfig{}, &st);
  ASSERT_EQ(out.size(), r.scan.size());
  std::map<int, std::size_t> hist;
  for (auto l : out.label)
    if (l) ++hist[l];
  std::printf("RELLIS-3D 000104: %zu returns, %zu in the field of view, %zu occluded, %zu projected:", r.scan.size(),
              st.in_fov, st.occluded, st.projected_points);
  for (const auto& [c, n] : hist) std::printf(" %s %zu", class_name(std::uint16_t(c)), n);
  std::printf("\n");

  // Without occlusion/footprint/sky rejection every in-view point projects: count it independently
  // of fuse() (the angle test as in §IV-A, then the image bounds).
  FusionConfig raw;
  raw.occlusion = false, raw.footprint_deg = 0, raw.reject_sky = false, raw.min_confidence = 0;
  std::size_t on_image = 0, on_sky = 0;
  for (const auto& p : r.scan.xyz) {
    const Eigen::Vector3d q = r.T_camera_lidar * p;
    if (q.z() < raw.min_depth || std::atan2(std::abs(q.x()), q.z()) > std::atan((r.camera.cx + 0.5) / r.camera.fx) ||
        std::atan2(std::abs(q.y()), q.z()) > std::atan((r.camera.cy + 0.5) / r.camera.fy))  // cy > h / 2
      continue;
    const auto uv = project(r.camera, q);
    const int u = int(std::floor(uv->x() + 0.5)), v = int(std::floor(uv->y() + 0.5));
    if (u < 0 || v < 0 || u >= r.camera.width || v >= r.camera.height) continue;
    ++on_image;
    on_sky += seg.label_at(u, v) == id(SemanticClass::Sky);
  }
  FusionStats raw_st;
  fuse(r.scan, r.T_camera_lidar, r.camera, seg, raw, &raw_st);
  EXPECT_EQ(raw_st.in_fov, on_image);
  // The calibration lines up: returns hardly ever land on sky pixels (tree-crown edges only).
  std::printf("  %zu points on the image, %zu on sky pixels\n", on_image, on_sky);
  EXPECT_GT(on_image, 7000u);  // ~ 77.7k returns x 37.7 deg / 360 deg of horizontal field of view
  EXPECT_LT(double(on_sky), 0.01 * double(on_image));
  // The stored transform itself (not inverted) looks elsewhere.
  FusionStats wrong;
  fuse(r.scan, read_transform(sylva::testing::data("rellis3d/transforms.yaml").string()), r.camera, seg, raw, &wrong);
  EXPECT_LT(wrong.in_fov, on_image / 2);

  // Known contents of the frame: a trail (dirt/mud -> ground) through grass, bushes and trees.
  EXPECT_GT(st.projected_points, on_image / 2);
  for (auto c : {SemanticClass::Ground, SemanticClass::Grass, SemanticClass::Shrub, SemanticClass::Canopy})
    EXPECT_GT(hist[id(c)], 200u) << class_name(id(c));
  EXPECT_EQ(hist[id(SemanticClass::Sky)], 0u);

  sylva::testing::TempDir tmp;
  io::write_png(tmp.file("overlay.png"), overlay(r.rgb, r.scan, r.T_camera_lidar, r.camera, OverlayColour::Class, &out, 3));
  EXPECT_EQ(io::read_png(tmp.file("overlay.png")).width, 1920);
  if (const char* keep = std::getenv("SYLVA_KEEP_OVERLAY"))
    io::write_png(keep, overlay(r.rgb, r.scan, r.T_camera_lidar, r.camera, OverlayColour::Range, nullptr, 3));
}
