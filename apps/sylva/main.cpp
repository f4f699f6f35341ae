// sylva command line: parses arguments, calls the library, reports.
// Exit codes (docs/ARCHITECTURE.md): 0 success, 1 runtime error, 2 usage error;
// every error is one line `sylva: error: <what> (<context>)` on stderr.
#include <cstdio>
#include <unistd.h>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "sylva/core/allocator.hpp"
#include "sylva/core/error.hpp"
#include "odometry_command.hpp"
#include "sylva/eval/trajectory_metrics.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/info.hpp"
#include "sylva/io/pcd.hpp"
#include "sylva/io/ply.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/sequence.hpp"

namespace {

struct ConvertArgs {
  std::string input, output, format;
  bool ascii = false;
};

int run_info(const std::string& input, const std::string& labels, bool as_json) {
  sylva::io::InfoOptions opt;
  opt.labels = labels;
  const nlohmann::json info = sylva::io::describe(input, opt);
  if (as_json) std::cout << info.dump(2) << "\n";
  else std::cout << sylva::io::format_info_text(info);
  return 0;
}

int run_convert(const ConvertArgs& a) {
  using namespace sylva::io;
  const FileKind kind = detect_kind(a.input);
  std::string ext = std::filesystem::path(a.output).extension().string();
  if (kind == FileKind::TumTrajectory || kind == FileKind::KittiPoses) {
    const Trajectory t = kind == FileKind::TumTrajectory ? read_tum(a.input) : read_kitti_poses(a.input);
    const std::string to = !a.format.empty() ? a.format : ext == ".tum" ? "tum" : ext == ".kitti" ? "kitti" : "";
    if (to == "tum") write_tum(a.output, t);
    else if (to == "kitti") write_kitti_poses(a.output, t);
    else throw sylva::Error("say --format tum or --format kitti for a trajectory output", a.output);
    return 0;
  }
  const CloudFile f = read_cloud(a.input);
  if (a.ascii && ext == ".ply") write_ply(a.output, f.cloud, PlyFormat::Ascii);
  else if (a.ascii && ext == ".pcd") write_pcd(a.output, f.cloud, PcdData::Ascii);
  else write_cloud(a.output, f.cloud);
  return 0;
}

struct EvalArgs {
  std::string gt, est, gt_times, est_times, align = "se3";
  double delta = 10.0;
  bool all_pairs = false, json = false;
};

sylva::io::Trajectory read_any_trajectory(const std::string& path, const std::string& times, bool& is_kitti) {
  using namespace sylva::io;
  const FileKind k = detect_kind(path);
  if (k == FileKind::TumTrajectory) {
    is_kitti = false;
    return read_tum(path);
  }
  if (k == FileKind::KittiPoses) {
    is_kitti = times.empty();
    return read_kitti_poses(path, times);
  }
  throw sylva::Error(std::string("not a trajectory (TUM or KITTI poses) but ") + to_string(k), path);
}

int run_eval_trajectory(const EvalArgs& a) {
  bool gt_kitti = false, est_kitti = false;
  const sylva::io::Trajectory gt = read_any_trajectory(a.gt, a.gt_times, gt_kitti);
  const sylva::io::Trajectory est = read_any_trajectory(a.est, a.est_times, est_kitti);
  sylva::eval::MetricsOptions opt;
  opt.align = sylva::eval::parse_alignment(a.align);
  opt.rpe_delta_m = a.delta;
  opt.all_pairs = a.all_pairs;
  // KITTI poses without times carry frame indices: associate by index, as evo does.
  opt.by_index = gt_kitti && est_kitti;
  const sylva::eval::TrajectoryMetrics m = sylva::eval::evaluate(gt, est, opt);
  const nlohmann::json j = sylva::eval::to_json(m);
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("ATE (%s aligned, %zu poses): rmse %.6f m, mean %.6f, median %.6f, max %.6f\n",
              sylva::eval::to_string(m.aligned_with).c_str(), m.ate.count, m.ate.rmse, m.ate.mean, m.ate.median,
              m.ate.max);
  std::printf("RPE (delta %.3g m, %zu pairs): rmse %.6f m, mean %.6f, median %.6f, max %.6f\n", m.rpe_delta_m,
              m.rpe.count, m.rpe.rmse, m.rpe.mean, m.rpe.median, m.rpe.max);
  std::printf("RPE (KITTI devkit, %zu segments): %.4f %%\n", m.kitti.segments, m.kitti.percent);
  std::printf("path length: %.3f m\n", m.path_length_m);
  return 0;
}

int run_simulate(const sylva::sim::SimulateOptions& opt, bool show_progress) {
  const auto progress = [&](int k, int n) {
    if (!show_progress) return;
    std::fprintf(stderr, "\rsimulate: frame %d/%d", k, n);
    if (k == n) std::fprintf(stderr, "\n");
  };
  const sylva::sim::SimulateSummary s = sylva::sim::simulate_sequence(opt, progress);
  std::printf("sylva simulate: %s, %d frames (%.1f s, %.1f m), %zu points, %zu IMU samples, %zu images -> %s\n",
              opt.preset.c_str(), s.frames, s.duration_s, s.path_length_m, s.points, s.imu_samples, s.images,
              opt.out.c_str());
  std::printf("  time: world %.2f s, lidar %.2f s (%.1f scans/s), camera %.2f s, total %.2f s\n", s.world_s, s.lidar_s,
              s.lidar_s > 0 ? s.frames / s.lidar_s : 0.0, s.camera_s, s.total_s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sylva::keep_freed_memory_in_heap();
  CLI::App app{"sylva: LiDAR-inertial odometry and traversability mapping under forest canopy", "sylva"};
  app.set_version_flag("--version", std::string(SYLVA_VERSION));
  // At most one subcommand; "none" is reported after parsing so that an unknown flag
  // is named as such rather than as a missing subcommand.
  app.require_subcommand(0, 1);
  bool quiet = false, progress = false;
  app.add_flag("--quiet", quiet, "No progress output");
  app.add_flag("--progress", progress, "Force progress output even when not on a terminal");

  std::string info_input, info_labels;
  bool info_json = false;
  CLI::App* info = app.add_subcommand("info", "What a file or sequence holds: points, fields, bounds, classes");
  info->add_option("INPUT", info_input, "Point cloud (.ply .pcd .las KITTI .bin), label, calib, trajectory or sequence")
      ->required();
  info->add_option("--labels", info_labels, "SemanticKITTI .label file for a KITTI .bin scan");
  info->add_flag("--json", info_json, "Print JSON");

  ConvertArgs conv;
  CLI::App* convert = app.add_subcommand("convert", "Convert between the formats io reads and writes");
  convert->add_option("IN", conv.input, "Input point cloud or trajectory")->required();
  convert->add_option("OUT", conv.output, "Output (.ply .pcd .bin; trajectories .tum .kitti)")->required();
  convert->add_flag("--ascii", conv.ascii, "Write ascii PLY/PCD instead of binary");
  convert->add_option("--format", conv.format, "Trajectory output format")->check(CLI::IsMember({"tum", "kitti"}));

  sylva::sim::SimulateOptions sim;
  CLI::App* simulate = app.add_subcommand("simulate", "Simulate a forest sequence with ground truth (docs/formats.md)");
  simulate->add_option("--preset", sim.preset, "Platform and world")
      ->check(CLI::IsMember(sylva::sim::preset_names()))
      ->capture_default_str();
  simulate->add_option("--frames", sim.frames, "LiDAR scans to simulate")->check(CLI::Range(1, 1000000))->capture_default_str();
  simulate->add_option("--seed", sim.seed, "World and noise seed")->capture_default_str();
  simulate->add_option("--out", sim.out, "Output sequence directory")->required();
  simulate->add_flag("--camera", sim.camera, "Also render camera images and class images");
  simulate->add_option("--lidar", sim.lidar, "Override the preset's LiDAR model")
      ->check(CLI::IsMember(sylva::sim::lidar_model_names()));

  sylva::app::OdometryArgs od;
  CLI::App* odometry = app.add_subcommand("odometry", "LiDAR-inertial odometry (D4.4 §2): trajectory.tum + report.json");
  odometry->add_option("INPUT", od.input, "sylva sequence or KITTI sequence directory")->required();
  odometry->add_option("--out", od.out, "Output directory")->required();
  odometry->add_flag("--no-imu", od.no_imu, "Plain LiDAR odometry: constant-velocity prediction, no gravity term");
  odometry->add_option("--frames", od.max_frames, "Process only the first N scans (0: all)");
  odometry->add_option("--config", od.config, "YAML file overriding the odometry defaults");

  EvalArgs ev;
  CLI::App* eval = app.add_subcommand("eval", "Metrics against ground truth");
  eval->require_subcommand(1);
  CLI::App* eval_traj = eval->add_subcommand("trajectory", "ATE and RPE, evo-compatible (docs/RESULTS.md)");
  eval_traj->add_option("--gt", ev.gt, "Reference trajectory (TUM or KITTI poses)")->required();
  eval_traj->add_option("--est", ev.est, "Estimated trajectory (TUM or KITTI poses)")->required();
  eval_traj->add_option("--gt-times", ev.gt_times, "KITTI times.txt for --gt");
  eval_traj->add_option("--est-times", ev.est_times, "KITTI times.txt for --est");
  eval_traj->add_option("--align", ev.align, "Alignment before the metrics")
      ->check(CLI::IsMember({"se3", "sim3", "none"}))
      ->capture_default_str();
  eval_traj->add_option("--delta", ev.delta, "RPE pair distance in metres")->check(CLI::PositiveNumber)->capture_default_str();
  eval_traj->add_flag("--all-pairs", ev.all_pairs, "RPE over all pairs at delta (evo --all_pairs)");
  eval_traj->add_flag("--json", ev.json, "Print JSON");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "sylva: error: " << e.what() << " (run 'sylva --help')\n";
    return 2;
  }

  if (app.get_subcommands().empty()) {
    std::cerr << "sylva: error: a command is required: info, convert, simulate, odometry or eval (run 'sylva --help')\n";
    return 2;
  }
  try {
    if (*info) return run_info(info_input, info_labels, info_json);
    if (*convert) return run_convert(conv);
    if (*eval_traj) return run_eval_trajectory(ev);
    if (*odometry) {
      od.progress = !quiet && (progress || isatty(2));
      return sylva::app::run_odometry(od);
    }
    if (*simulate) return run_simulate(sim, !quiet && (progress || isatty(2)));
  } catch (const sylva::Error& e) {
    std::cerr << "sylva: error: " << e.message() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "sylva: error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "sylva: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
