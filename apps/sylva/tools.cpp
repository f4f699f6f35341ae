#include "tools.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "sylva/core/error.hpp"
#include "sylva/eval/trajectory_metrics.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/info.hpp"
#include "sylva/io/pcd.hpp"
#include "sylva/io/ply.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/pipeline/system_config.hpp"
#include "sylva/ros/recording_info.hpp"
#include "sylva/ros/sequence_bag.hpp"
#include "sylva/sim/lidar.hpp"

namespace sylva::app {

namespace {

int run_info(const ToolArgs& a) {
  if (ros::is_recording(a.info_input)) {  // bags and pcaps: sylva_ros
    if (!a.info_labels.empty()) throw Error("--labels applies to KITTI .bin scans only", a.info_labels);
    const nlohmann::json info = ros::describe_recording(a.info_input, a.info_meta, a.info_sensor);
    std::cout << (a.info_json ? info.dump(2) + "\n" : ros::format_recording_text(info));
    return 0;
  }
  if (!a.info_meta.empty()) throw Error("--meta applies to Ouster pcap files only", a.info_meta);
  if (!a.info_sensor.empty()) throw Error("--sensor applies to Ouster pcap files only", a.info_sensor);
  io::InfoOptions opt;
  opt.labels = a.info_labels;
  const nlohmann::json info = io::describe(a.info_input, opt);
  std::cout << (a.info_json ? info.dump(2) + "\n" : io::format_info_text(info));
  return 0;
}

int convert_to_bag(const ToolArgs& a) {
  if (io::detect_kind(a.convert_in) != io::FileKind::SylvaSequence)
    throw Error("only a sylva sequence converts to an .mcap bag", a.convert_in);
  if (!a.convert_format.empty() && a.convert_format != "t" && a.convert_format != "time")
    throw Error("--format for a bag is t (uint32 ns, Ouster) or time (float s, Velodyne)", a.convert_format);
  const auto s = ros::write_sequence_bag(a.convert_in, a.convert_out,
                                         a.convert_format == "time" ? ros::TimeField::FloatSeconds : ros::TimeField::OusterNs);
  std::printf("sylva convert: %zu scans (%zu points), %zu IMU samples -> %s\n", s.scans, s.points, s.imu_samples,
              a.convert_out.c_str());
  return 0;
}

int run_convert(const ToolArgs& a) {
  const io::FileKind kind = io::detect_kind(a.convert_in);
  const std::string ext = std::filesystem::path(a.convert_out).extension().string();
  if (ext == ".mcap") return convert_to_bag(a);
  if (kind == io::FileKind::TumTrajectory || kind == io::FileKind::KittiPoses) {
    const io::Trajectory t = kind == io::FileKind::TumTrajectory ? io::read_tum(a.convert_in) : io::read_kitti_poses(a.convert_in);
    const std::string to = !a.convert_format.empty() ? a.convert_format : ext == ".tum" ? "tum" : ext == ".kitti" ? "kitti" : "";
    if (to == "tum") io::write_tum(a.convert_out, t);
    else if (to == "kitti") io::write_kitti_poses(a.convert_out, t);
    else throw Error("say --format tum or --format kitti for a trajectory output", a.convert_out);
    return 0;
  }
  const io::CloudFile f = io::read_cloud(a.convert_in);
  if (a.convert_ascii && ext == ".ply") io::write_ply(a.convert_out, f.cloud, io::PlyFormat::Ascii);
  else if (a.convert_ascii && ext == ".pcd") io::write_pcd(a.convert_out, f.cloud, io::PcdData::Ascii);
  else io::write_cloud(a.convert_out, f.cloud);
  return 0;
}

io::Trajectory read_any_trajectory(const std::string& path, const std::string& times, bool& is_kitti) {
  const io::FileKind k = io::detect_kind(path);
  if (k == io::FileKind::TumTrajectory) {
    is_kitti = false;
    return io::read_tum(path);
  }
  if (k == io::FileKind::KittiPoses) {
    is_kitti = times.empty();
    return io::read_kitti_poses(path, times);
  }
  throw Error(std::string("not a trajectory (TUM or KITTI poses) but ") + io::to_string(k), path);
}

int run_eval_trajectory(const ToolArgs& a) {
  bool gt_kitti = false, est_kitti = false;
  const io::Trajectory gt = read_any_trajectory(a.eval_gt, a.eval_gt_times, gt_kitti);
  const io::Trajectory est = read_any_trajectory(a.eval_est, a.eval_est_times, est_kitti);
  eval::MetricsOptions opt;
  opt.align = eval::parse_alignment(a.eval_align);
  opt.rpe_delta_m = a.eval_delta;
  opt.all_pairs = a.eval_all_pairs;
  opt.by_index = gt_kitti && est_kitti;  // KITTI poses without times carry frame indices (evo)
  const eval::TrajectoryMetrics m = eval::evaluate(gt, est, opt);
  if (a.eval_json) {
    std::cout << eval::to_json(m).dump(2) << "\n";
    return 0;
  }
  std::printf("ATE (%s aligned, %zu poses): rmse %.6f m, mean %.6f, median %.6f, max %.6f\n",
              eval::to_string(m.aligned_with).c_str(), m.ate.count, m.ate.rmse, m.ate.mean, m.ate.median, m.ate.max);
  std::printf("RPE (delta %.3g m, %zu pairs): rmse %.6f m, mean %.6f, median %.6f, max %.6f\n", m.rpe_delta_m,
              m.rpe.count, m.rpe.rmse, m.rpe.mean, m.rpe.median, m.rpe.max);
  std::printf("RPE (KITTI devkit, %zu segments): %.4f %%\n", m.kitti.segments, m.kitti.percent);
  std::printf("path length: %.3f m\n", m.path_length_m);
  return 0;
}

int run_simulate(const sim::SimulateOptions& opt, bool show_progress) {
  const auto progress = [&](int k, int n) {
    if (!show_progress) return;
    std::fprintf(stderr, "\rsimulate: frame %d/%d", k, n);
    if (k == n) std::fprintf(stderr, "\n");
  };
  const sim::SimulateSummary s = sim::simulate_sequence(opt, progress);
  std::printf("sylva simulate: %s, %d frames (%.1f s, %.1f m), %zu points, %zu IMU samples, %zu images -> %s\n",
              opt.preset.c_str(), s.frames, s.duration_s, s.path_length_m, s.points, s.imu_samples, s.images, opt.out.c_str());
  std::printf("  time: world %.2f s, lidar %.2f s (%.1f scans/s), camera %.2f s, total %.2f s\n", s.world_s, s.lidar_s,
              s.lidar_s > 0 ? s.frames / s.lidar_s : 0.0, s.camera_s, s.total_s);
  return 0;
}

void add_info_convert(CLI::App& app, ToolArgs& a, ToolCommands& c) {
  c.info = app.add_subcommand("info", "What a file or sequence holds: points, fields, bounds, classes");
  c.info->add_option("INPUT", a.info_input, "Point cloud (.ply .pcd .las KITTI .bin), label, calib, trajectory, sequence, ROS 2 bag or Ouster pcap")
      ->required();
  c.info->add_option("--labels", a.info_labels, "SemanticKITTI .label file for a KITTI .bin scan");
  c.info->add_option("--meta", a.info_meta, "Ouster sensor metadata .json for a .pcap (default: found beside it)");
  c.info->add_option("--sensor", a.info_sensor, "Ouster pcap of several sensors: lidar UDP port, serial number or IPv4 address (default: the metadata's)");
  c.info->add_flag("--json", a.info_json, "Print JSON");
  c.convert = app.add_subcommand("convert", "Convert between the formats io reads and writes");
  c.convert->add_option("IN", a.convert_in, "Input point cloud or trajectory")->required();
  c.convert->add_option("OUT", a.convert_out, "Output (.ply .pcd .bin; trajectories .tum .kitti; sequence -> .mcap bag)")->required();
  c.convert->add_flag("--ascii", a.convert_ascii, "Write ascii PLY/PCD instead of binary");
  c.convert->add_option("--format", a.convert_format, "Trajectory output format (tum, kitti); for a .mcap bag the point time field (t, time)")
      ->check(CLI::IsMember({"tum", "kitti", "t", "time"}));
}

void add_simulate_eval(CLI::App& app, ToolArgs& a, ToolCommands& c) {
  sim::SimulateOptions& s = a.simulate;
  c.simulate = app.add_subcommand("simulate", "Simulate a forest sequence with ground truth (docs/formats.md)");
  c.simulate->add_option("--preset", s.preset, "Platform and world")->check(CLI::IsMember(sim::preset_names()))->capture_default_str();
  c.simulate->add_option("--frames", s.frames, "LiDAR scans to simulate")->check(CLI::Range(1, 1000000))->capture_default_str();
  c.simulate->add_option("--seed", s.seed, "World and noise seed")->capture_default_str();
  c.simulate->add_option("--out", s.out, "Output sequence directory")->required();
  c.simulate->add_flag("--camera", s.camera, "Also render camera images and class images");
  c.simulate->add_option("--lidar", s.lidar, "Override the preset's LiDAR model")->check(CLI::IsMember(sim::lidar_model_names()));
  c.simulate->add_flag("--loop", s.loop, "Drive the trail there and back for the whole run (long runs that revisit the area)");
  c.simulate->add_option("--mount-height", s.mount_height_m, "LiDAR height above the ground under the base, m (default: the preset's)")
      ->check(CLI::Range(0.1, 10.0));
  c.simulate->add_option("--mount-pitch", s.mount_pitch_deg, "LiDAR pitched down by this angle, degrees")->check(CLI::Range(-30.0, 30.0));
  c.simulate->add_option("--self-returns", s.self_returns, "Returns from the robot's body: 1 on, 0 off (default: the preset's)")
      ->check(CLI::IsMember({0, 1}));
  CLI::App* eval = app.add_subcommand("eval", "Metrics against ground truth");
  eval->require_subcommand(1);
  c.eval_trajectory = eval->add_subcommand("trajectory", "ATE and RPE, evo-compatible (docs/RESULTS.md)");
  CLI::App* e = c.eval_trajectory;
  e->add_option("--gt", a.eval_gt, "Reference trajectory (TUM or KITTI poses)")->required();
  e->add_option("--est", a.eval_est, "Estimated trajectory (TUM or KITTI poses)")->required();
  e->add_option("--gt-times", a.eval_gt_times, "KITTI times.txt for --gt");
  e->add_option("--est-times", a.eval_est_times, "KITTI times.txt for --est");
  e->add_option("--align", a.eval_align, "Alignment before the metrics")->check(CLI::IsMember({"se3", "sim3", "none"}))->capture_default_str();
  e->add_option("--delta", a.eval_delta, "RPE pair distance in metres")->check(CLI::PositiveNumber)->capture_default_str();
  e->add_flag("--all-pairs", a.eval_all_pairs, "RPE over all pairs at delta (evo --all_pairs)");
  e->add_flag("--json", a.eval_json, "Print JSON");
  c.config = app.add_subcommand("config", "Print the full default configuration (the YAML every --config reads)");
}

}  // namespace

ToolCommands add_tool_commands(CLI::App& app, ToolArgs& a) {
  ToolCommands c;
  add_info_convert(app, a, c);
  add_simulate_eval(app, a, c);
  return c;
}

int run_tool(const ToolCommands& c, const ToolArgs& a, bool progress) {
  if (*c.info) return run_info(a);
  if (*c.convert) return run_convert(a);
  if (*c.eval_trajectory) return run_eval_trajectory(a);
  if (*c.simulate) return run_simulate(a.simulate, progress);
  if (*c.config) {
    std::cout << pipeline::default_config_yaml();
    return 0;
  }
  return -1;
}

}  // namespace sylva::app
