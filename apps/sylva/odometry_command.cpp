#include "odometry_command.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/eval/trajectory_metrics.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/kitti.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/odometry/odometry.hpp"
#include "sylva/ros/result_bag.hpp"
#include "sylva/ros/sequence_bag.hpp"
#include "lidar_input.hpp"
#include "report_util.hpp"
#include "scan_gate.hpp"

namespace sylva::app {
namespace fs = std::filesystem;
using nlohmann::json;

int run_odometry(const OdometryArgs& args) {
  using clock = std::chrono::steady_clock;
  const auto t_begin = clock::now();
  odometry::OdometryConfig config;
  if (!args.config.empty()) config = load_config<odometry::OdometryConfig>(args.config);
  if (args.no_imu) config.use_imu = false;
  if (!args.lidar_topic.empty() || !args.imu_topic.empty()) {
    const io::FileKind k = io::detect_kind(args.input);
    if (k != io::FileKind::Mcap && k != io::FileKind::Rosbag2)
      throw Error("--lidar-topic and --imu-topic apply to ROS 2 bags only", args.input);
  }
  LidarInput in = open_lidar_input(args.input, args.lidar_topic, args.imu_topic, "odometry");
  if (args.max_frames > 0) in.frames = std::min(in.frames, args.max_frames);
  if (in.imu.empty()) config.use_imu = false;
  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (ec) throw Error("cannot create output directory: " + ec.message(), args.out);

  odometry::LidarInertialOdometry lio(config, in.T_base_lidar, in.T_base_imu);
  std::vector<double> t_odometry, t_total;
  std::size_t imu_next = 0, gaps = 0, gravity_frames = 0, iterations = 0;
  std::vector<double> rss_every_500;
  ScanGate gate;
  // Per-frame diagnostics (docs/formats.md): what a user checks when a run goes wrong.
  std::string frames_csv = "frame,time_s,points,keypoints,iterations,correspondences,threshold_m,beta,imu_used,gravity_term,ms\n";
  // The next scan is read while this one registers (reading a PLY scan is ~10 % of a frame).
  std::future<PointCloud> next = std::async(std::launch::async, in.load_scan, std::size_t(0));
  for (std::size_t k = 0; k < in.frames; ++k) {
    const auto t0 = clock::now();
    std::optional<PointCloud> loaded;
    std::string load_error;
    try {
      loaded = next.get();
    } catch (const Error& e) {
      load_error = e.message();
    }
    if (k + 1 < in.frames) next = std::async(std::launch::async, in.load_scan, k + 1);
    std::optional<PointCloud> admitted = gate.admit(k, std::move(loaded), load_error);  // bad scans: warn, skip
    if (!admitted) continue;
    PointCloud scan = std::move(*admitted);
    // IMU samples up to this scan's end.
    const double t_end = scan.stamp + (scan.has_time() ? *std::max_element(scan.time.begin(), scan.time.end()) : 0.0);
    std::vector<ImuSample> imu;
    while (imu_next < in.imu.size() && in.imu[imu_next].t <= t_end + 1e-9) imu.push_back(in.imu[imu_next++]);
    const auto t1 = clock::now();
    const odometry::FrameResult r = lio.register_frame(scan, config.use_imu ? imu : std::vector<ImuSample>{});
    const auto t2 = clock::now();
    gaps += r.imu_gap ? 1 : 0;
    gravity_frames += r.gravity_term ? 1 : 0;
    iterations += std::size_t(std::max(r.iterations, 0));
    t_odometry.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    t_total.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
    char line[256];
    std::snprintf(line, sizeof line, "%zu,%.6f,%zu,%zu,%d,%zu,%.5f,%.6g,%d,%d,%.2f\n", k, r.time, scan.size(),
                  r.keypoints.size(), r.iterations, r.correspondences, r.threshold, r.beta, int(r.imu_used),
                  int(r.gravity_term), t_odometry.back());
    frames_csv += line;
    if ((k + 1) % 500 == 0) rss_every_500.push_back(current_rss_mb());  // bounded memory check
    if (args.progress) std::fprintf(stderr, "\rodometry: frame %zu/%zu", k + 1, in.frames);
  }
  if (args.progress) std::fprintf(stderr, "\n");
  const double wall_s = std::chrono::duration<double>(clock::now() - t_begin).count();

  io::Trajectory est;
  est.stamps = lio.times();
  est.poses = lio.poses();
  io::write_tum((fs::path(args.out) / "trajectory.tum").string(), est);
  io::write_kitti_poses((fs::path(args.out) / "trajectory.kitti").string(), est);
  if (!args.mcap.empty()) {  // nav_msgs/Odometry, /tf and nav_msgs/Path for Foxglove / RViz
    ros::ResultBag bag(args.mcap);
    for (std::size_t k = 0; k < est.size(); ++k) bag.add_pose(est.stamps[k], est.poses[k]);
    bag.close();
  }

  json report;
  report["sylva_version"] = SYLVA_VERSION;
  report["input"] = args.input;
  report["frames"] = in.frames;
  report["frames_skipped"] = gate.report();
  report["timing_ms"] = {{"odometry", stats_ms(t_odometry)}, {"total", stats_ms(t_total)}};
  report["hz"] = double(in.frames) / wall_s;
  report["imu"] = {{"used", config.use_imu}, {"gap_frames", gaps}, {"gravity_term_frames", gravity_frames}};
  report["icp"] = {{"iterations_mean", double(iterations) / double(in.frames)},
                   {"local_map_voxels", lio.local_map().num_voxels()},
                   {"local_map_points", lio.local_map().num_points()}};
  if (!in.gt.empty()) {
    report["odometry"] = odometry_metrics_block(io::read_tum(in.gt), est);
  }
  report["peak_rss_mb"] = peak_rss_mb();
  report["rss_mb_every_500_frames"] = rss_every_500;
  write_file_atomic((fs::path(args.out) / "frames.csv").string(), frames_csv);
  write_file_atomic((fs::path(args.out) / "report.json").string(), report.dump(2) + "\n");

  std::printf("sylva odometry: %zu frames, %.1f Hz end to end, odometry %.1f ms/frame (p95 %.1f)%s\n",
              in.frames, report["hz"].get<double>(), report["timing_ms"]["odometry"]["mean"].get<double>(),
              report["timing_ms"]["odometry"]["p95"].get<double>(), config.use_imu ? " with IMU" : " LiDAR only");
  if (report.contains("odometry"))
    std::printf("  ATE %.3f m (SE(3) aligned), RPE %.2f %% over %.1f m\n",
                report["odometry"]["ate_rmse_m"].get<double>(), report["odometry"]["rpe_percent"].get<double>(),
                report["odometry"]["path_length_m"].get<double>());
  if (gaps) std::fprintf(stderr, "sylva: warning: %zu frames had IMU gaps (constant velocity used)\n", gaps);
  return 0;
}

}  // namespace sylva::app
