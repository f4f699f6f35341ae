// Merged-map update rate of the semantic grid (issue 9 target: >= 10 Hz on 2 cores).
//   sylva_bench_grid SEQUENCE [FRAMES]
// Scans are read and moved to the world with the simulator's poses first; the timed part is
// SemanticGrid::integrate + update (every layer, the merged map and both slope layers).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/grid/semantic_grid.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/odometry/deskew.hpp"

int main(int argc, char** argv) try {
  using namespace sylva;
  if (argc < 2) {
    std::fprintf(stderr, "usage: sylva_bench_grid SEQUENCE [FRAMES]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const io::SequenceMeta meta = io::read_sequence_meta(dir);
  const int frames = std::min(meta.frames, argc > 2 ? std::atoi(argv[2]) : meta.frames);
  const io::Trajectory gt = io::read_tum(dir + "/gt/poses_imu.tum");
  const SE3 T_base_lidar = io::from_pose_array(meta.lidar.T_base_lidar);
  std::vector<PointCloud> clouds(static_cast<std::size_t>(frames));
  std::vector<Eigen::Vector3d> origins(clouds.size()), bases(clouds.size());
  for (int k = 0; k < frames; ++k) {
    PointCloud scan = io::read_sequence_scan(dir, k).cloud;
    remove_non_finite(scan);
    const auto [ts, te] = scan_time_span(scan);
    const SE3 T_end = io::pose_at(gt, te);
    const odometry::WorldScan w = odometry::world_scan(scan, T_base_lidar, io::pose_at(gt, ts), T_end, meta.lidar.min_range);
    clouds[std::size_t(k)].xyz = w.points;
    clouds[std::size_t(k)].label = w.labels;
    origins[std::size_t(k)] = w.origin;
    bases[std::size_t(k)] = T_end.translation();
  }
  grid::SemanticGrid g(grid::GridConfig{}, meta.robot_height_m);
  std::vector<double> ms;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < clouds.size(); ++k) {
    const auto t = std::chrono::steady_clock::now();
    g.integrate(clouds[k], origins[k]);
    g.update(bases[k]);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count());
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::sort(ms.begin(), ms.end());
  std::size_t points = 0;
  for (const auto& c : clouds) points += c.size();
  std::printf("grid update: %d frames, %.0f points/frame, %.0fx%.0f m at %.2f m: mean %.1f ms, p50 %.1f, p95 %.1f, max %.1f -> %.1f Hz\n",
              frames, double(points) / frames, g.config().length, g.config().length, g.config().resolution,
              1e3 * total / frames, ms[ms.size() / 2], ms[std::size_t(0.95 * double(ms.size() - 1))], ms.back(),
              double(frames) / total);
  return 0;
} catch (const sylva::Error& e) {
  std::fprintf(stderr, "sylva_bench_grid: error: %s\n", e.message().c_str());
  return 1;
}
