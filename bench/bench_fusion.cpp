// Image-LiDAR fusion speed (issue 8 target: one OS1-64 scan with one 1280x720 image <= 10 ms on
// 2 cores): a simulated ugv-trail OS1-64 scan and a ground-truth class image rendered at 1280x720.
//   build/bench/sylva_bench_fusion
#include <filesystem>

#include <benchmark/benchmark.h>

#include "sylva/fusion/calibration.hpp"
#include "sylva/fusion/fusion.hpp"
#include "sylva/fusion/segmentation.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/sim/camera.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/scene.hpp"
#include "sylva/sim/sequence.hpp"
#include "sylva/sim/trajectory.hpp"

using namespace sylva;

namespace {

struct Frame {
  sim::Preset preset = sim::preset("ugv-trail");
  sim::World world = sim::generate_world(preset.world);
  sim::Scene scene{world};
  sim::PlatformTrajectory traj = sim::PlatformTrajectory::plan(world, preset.platform, preset.trajectory, 10.0, 1);
  PointCloud scan;
  fusion::CameraModel camera;
  fusion::Segmentation segmentation;
  SE3 T_camera_lidar;
  Frame() {
    const double t0 = 5.0;  // moving
    scene.set_time(t0 + 0.05);
    scan = sim::simulate_scan(scene, sim::lidar_model("os1-64"), [&](double t) { return traj.at(t).pose * preset.T_base_lidar; },
                              t0, 1);
    sim::CameraModel cm;
    cm.width = 1280, cm.height = 720, cm.fx = cm.fy = 640, cm.cx = 639.5, cm.cy = 359.5;  // 90 deg x 59 deg
    const sim::CameraImage img = sim::render_camera(scene, cm, traj.at(t0 + 0.05).pose * preset.T_base_camera);
    camera.width = cm.width, camera.height = cm.height, camera.fx = cm.fx, camera.fy = cm.fy, camera.cx = cm.cx,
    camera.cy = cm.cy;
    segmentation = fusion::segment_ground_truth({img.width, img.height, 1, img.label});
    T_camera_lidar = preset.T_base_camera.inverse() * preset.T_base_lidar;
  }
};
Frame& frame() {
  static Frame f;  // built once, outside the timing
  return f;
}

void BM_FuseOs1_64_1280x720(benchmark::State& state) {
  Frame& f = frame();
  fusion::FusionConfig cfg;
  fusion::FusionStats st;
  for (auto _ : state) benchmark::DoNotOptimize(fusion::fuse(f.scan, f.T_camera_lidar, f.camera, f.segmentation, cfg, &st));
  state.counters["points"] = double(f.scan.size());
  state.counters["projected"] = double(st.projected_points);
}
BENCHMARK(BM_FuseOs1_64_1280x720)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same with the points moved to the image time first (§IV-A).
void BM_DeskewAndFuseOs1_64_1280x720(benchmark::State& state) {
  Frame& f = frame();
  fusion::FusionConfig cfg;
  const auto pose = [&](double t) { return f.traj.at(t).pose * f.preset.T_base_lidar; };
  for (auto _ : state) {
    const PointCloud at = fusion::at_time(f.scan, pose, 5.05);
    benchmark::DoNotOptimize(fusion::fuse(at, f.T_camera_lidar, f.camera, f.segmentation, cfg));
  }
}
BENCHMARK(BM_DeskewAndFuseOs1_64_1280x720)->Unit(benchmark::kMillisecond)->UseRealTime();

// The real RELLIS-3D frame: OS1-64 (131072 slots) with a 1920x1200 label image at fx 2814.
void BM_FuseRellis1920x1200(benchmark::State& state) {
  const std::string d = std::string(SYLVA_SHARED_DATA) + "/rellis3d";
  if (!std::filesystem::exists(d + "/000104.bin")) {
    state.SkipWithError("shared data not found: ../shared/data/rellis3d");
    return;
  }
  const PointCloud scan = io::read_cloud(d + "/000104.bin").cloud;
  fusion::CameraModel cam = fusion::read_intrinsics(d + "/camera_info.txt");
  cam.distortion = {-0.134313, -0.025905, 0.002181, 0.00084, 0.0};
  const io::Image8 labels = fusion::read_image(d + "/frame000104-1581624663_149.png", true);
  cam.width = labels.width, cam.height = labels.height;
  const fusion::Segmentation seg = fusion::segment_files(labels, {}, nullptr);
  const SE3 T = fusion::read_transform(d + "/transforms.yaml").inverse();
  fusion::FusionConfig cfg;
  for (auto _ : state) benchmark::DoNotOptimize(fusion::fuse(scan, T, cam, seg, cfg));
}
BENCHMARK(BM_FuseRellis1920x1200)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
