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
#include "grid_command.hpp"
#include "learning_commands.hpp"
#include "fuse_command.hpp"
#include "map_command.hpp"
#include "odometry_command.hpp"
#include "run_command.hpp"
#include "view_command.hpp"
#include "sylva/eval/trajectory_metrics.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/info.hpp"
#include "sylva/io/pcd.hpp"
#include "sylva/io/ply.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/ros/recording_info.hpp"
#include "sylva/ros/sequence_bag.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/sequence.hpp"

namespace {

struct ConvertArgs {
  std::string input, output, format;
  bool ascii = false;
};

int run_info(const std::string& input, const std::string& labels, const std::string& meta, bool as_json) {
  if (sylva::ros::is_recording(input)) {  // bags and pcaps: sylva_ros
    if (!labels.empty()) throw sylva::Error("--labels applies to KITTI .bin scans only", labels);
    const nlohmann::json info = sylva::ros::describe_recording(input, meta);
    if (as_json) std::cout << info.dump(2) << "\n";
    else std::cout << sylva::ros::format_recording_text(info);
    return 0;
  }
  if (!meta.empty()) throw sylva::Error("--meta applies to Ouster pcap files only", meta);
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
  if (ext == ".mcap") {
    if (kind != FileKind::SylvaSequence) throw sylva::Error("only a sylva sequence converts to an .mcap bag", a.input);
    if (!a.format.empty() && a.format != "t" && a.format != "time")
      throw sylva::Error("--format for a bag is t (uint32 ns, Ouster) or time (float s, Velodyne)", a.format);
    const auto s = sylva::ros::write_sequence_bag(
        a.input, a.output, a.format == "time" ? sylva::ros::TimeField::FloatSeconds : sylva::ros::TimeField::OusterNs);
    std::printf("sylva convert: %zu scans (%zu points), %zu IMU samples -> %s\n", s.scans, s.points, s.imu_samples,
                a.output.c_str());
    return 0;
  }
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

  std::string info_input, info_labels, info_meta;
  bool info_json = false;
  CLI::App* info = app.add_subcommand("info", "What a file or sequence holds: points, fields, bounds, classes");
  info->add_option("INPUT", info_input, "Point cloud (.ply .pcd .las KITTI .bin), label, calib, trajectory, sequence, ROS 2 bag or Ouster pcap")
      ->required();
  info->add_option("--labels", info_labels, "SemanticKITTI .label file for a KITTI .bin scan");
  info->add_option("--meta", info_meta, "Ouster sensor metadata .json for a .pcap (default: found beside it)");
  info->add_flag("--json", info_json, "Print JSON");

  ConvertArgs conv;
  CLI::App* convert = app.add_subcommand("convert", "Convert between the formats io reads and writes");
  convert->add_option("IN", conv.input, "Input point cloud or trajectory")->required();
  convert->add_option("OUT", conv.output, "Output (.ply .pcd .bin; trajectories .tum .kitti; sequence -> .mcap bag)")->required();
  convert->add_flag("--ascii", conv.ascii, "Write ascii PLY/PCD instead of binary");
  convert->add_option("--format", conv.format, "Trajectory output format (tum, kitti); for a .mcap bag the point time field (t, time)")
      ->check(CLI::IsMember({"tum", "kitti", "t", "time"}));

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
  simulate->add_flag("--loop", sim.loop, "Drive the trail there and back for the whole run (long runs that revisit the area)");

  sylva::app::OdometryArgs od;
  CLI::App* odometry = app.add_subcommand("odometry", "LiDAR-inertial odometry (D4.4 §2): trajectory.tum + report.json");
  odometry->add_option("INPUT", od.input, "sylva sequence, KITTI sequence directory or ROS 2 bag (.mcap, rosbag2 dir)")->required();
  odometry->add_option("--out", od.out, "Output directory")->required();
  odometry->add_flag("--no-imu", od.no_imu, "Plain LiDAR odometry: constant-velocity prediction, no gravity term");
  odometry->add_option("--frames", od.max_frames, "Process only the first N scans (0: all)");
  odometry->add_option("--config", od.config, "YAML file overriding the odometry defaults");
  odometry->add_option("--lidar-topic", od.lidar_topic, "Bag: PointCloud2 topic (default: the only one)");
  odometry->add_option("--imu-topic", od.imu_topic, "Bag: Imu topic (default: the only one)");
  odometry->add_option("--mcap", od.mcap, "Also write Odometry, Path and /tf as a ROS 2 MCAP bag");

  sylva::app::MapArgs mp;
  CLI::App* map = app.add_subcommand("map", "VDB occupancy + traversability map (D4.4 §4): map.vdb, map.ply + report.json");
  map->add_option("INPUT", mp.input, "sylva sequence")->required();
  map->add_option("--out", mp.out, "Output directory")->required();
  map->add_option("--poses", mp.poses, "odometry (sylva's LIO), gt (the simulator's) or a TUM file of base poses")
      ->capture_default_str();
  map->add_option("--config", mp.config, "YAML file overriding the map defaults (voxel_size, max_range, ...)");
  map->add_option("--frames", mp.frames, "Map only the first N scans")->check(CLI::NonNegativeNumber);

  sylva::app::RunArgs rn;
  CLI::App* run = app.add_subcommand(
      "run", "The full system (D4.4 Fig. 2) on threads: odometry, traversability, VDB map, grid + report.json");
  run->add_option("INPUT", rn.input, "sylva sequence, KITTI sequence directory or ROS 2 bag (.mcap, rosbag2 dir)")->required();
  run->add_option("--out", rn.out, "Output directory")->required();
  run->add_option("--poses", rn.poses, "odometry (sylva's LIO) or gt (the simulator's)")
      ->check(CLI::IsMember({"odometry", "gt"}))
      ->capture_default_str();
  run->add_option("--scores", rn.scores, "model (the traversability network) or labels (the simulator's classes)")
      ->check(CLI::IsMember({"model", "labels"}))
      ->capture_default_str();
  run->add_option("--model", rn.model, "Trained model (default: models/traversability.pt)");
  run->add_flag("--no-grid", rn.no_grid, "Skip the semantic grid (Overcoming Nature)");
  run->add_option("--config", rn.config, "YAML file with odometry:, map: and grid: sections overriding the defaults");
  run->add_option("--frames", rn.max_frames, "Process only the first N scans (0: all)");
  run->add_option("--mcap", rn.mcap, "Also write the results as ROS 2 messages in an MCAP file (Odometry, /tf, Path, traversability PointCloud2, GridMap)");
  run->add_option("--queue", rn.queue_capacity, "Frames each queue between stages holds at most")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  sylva::app::ViewArgs vw;
  CLI::App* view = app.add_subcommand("view", "Serve a 3D viewer of an output directory on 127.0.0.1 (three.js page, Ctrl-C to stop)");
  view->add_option("DIR", vw.dir, "Output directory of sylva run, map or grid")->required();
  view->add_option("--port", vw.port, "TCP port on 127.0.0.1 (0: any free port)")->capture_default_str();
  view->add_option("--max-points", vw.max_points, "Map points sent at most (voxel-decimated beyond)")->capture_default_str();
  view->add_option("--web", vw.web, "The viewer page's folder (default: viewer/ beside the binary)");

  sylva::app::TrainArgs tr;
  CLI::App* train = app.add_subcommand("train", "Train the sparse traversability network (D4.4 §3): model.pt + log.csv");
  train->add_option("--train", tr.train, "Training sylva sequences");
  train->add_option("--val", tr.val, "Validation sylva sequences (held out by sequence)");
  train->add_option("--out", tr.out, "Output directory");
  train->add_option("--config", tr.config, "YAML file with net: and train: sections overriding the defaults");
  train->add_option("--iterations", tr.iterations, "Training iterations (scans)")->check(CLI::NonNegativeNumber);
  train->add_flag("--resume", tr.resume, "Continue from --out's checkpoint");
  train->add_flag("--summary", tr.summary, "Print the network's parameters and their count");

  sylva::app::ClassifyArgs cl;
  CLI::App* classify = app.add_subcommand("classify", "Per-point traversability scores + 4-class labels (D4.4 §3) + report.json");
  classify->add_option("INPUT", cl.input, "sylva sequence")->required();
  classify->add_option("--model", cl.model, "Trained model (models/traversability.pt)")->required();
  classify->add_option("--out", cl.out, "Output directory")->required();
  classify->add_option("--frames", cl.frames, "Classify only the first N scans")->check(CLI::NonNegativeNumber);

  sylva::app::LabelTransferArgs lt;
  CLI::App* label_transfer = app.add_subcommand(
      "label-transfer", "Labels of an aggregated labelled cloud onto a sequence's raw scans by their poses (D4.4 §3)");
  label_transfer->add_option("CLOUD", lt.cloud, "Aggregated labelled cloud, world frame (PLY/PCD/LAS with labels)")->required();
  label_transfer->add_option("INPUT", lt.input, "sylva sequence")->required();
  label_transfer->add_option("--out", lt.out, "Output directory: labels/NNNNNN.bin (uint16 per point), report.json")->required();
  label_transfer->add_option("--poses", lt.poses, "gt (the simulator's) or a TUM file of base poses")->capture_default_str();
  label_transfer->add_option("--max-distance", lt.max_distance, "Nearest-neighbour distance limit (m)")->capture_default_str();
  label_transfer->add_option("--frames", lt.frames, "Only the first N scans")->check(CLI::NonNegativeNumber);

  sylva::app::GridArgs gr;
  CLI::App* grid = app.add_subcommand("grid", "Semantic-geometric grid (Overcoming Nature §IV): layers, merged map + report.json");
  grid->add_option("INPUT", gr.input, "sylva sequence")->required();
  grid->add_option("--out", gr.out, "Output directory")->required();
  grid->add_option("--poses", gr.poses, "odometry (sylva's LIO), gt (the simulator's) or a TUM file of base poses")
      ->capture_default_str();
  grid->add_option("--semantics", gr.semantics, "labels (the simulator's per-point classes) or camera (image-LiDAR fusion)")
      ->check(CLI::IsMember({"labels", "camera"}))
      ->capture_default_str();
  grid->add_option("--config", gr.config, "YAML file overriding the grid defaults (resolution, obstacle_threshold, ...)");
  grid->add_option("--frames", gr.frames, "Process only the first N scans")->check(CLI::NonNegativeNumber);

  sylva::app::FuseArgs fu;
  CLI::App* fuse = app.add_subcommand(
      "fuse", "Image-LiDAR semantic fusion (Overcoming Nature §IV-A): fused.ply + overlay.png + report.json");
  fuse->add_option("INPUT", fu.input, "Scan (.ply .pcd .las KITTI .bin), or a sylva sequence (every camera frame)")->required();
  fuse->add_option("--out", fu.out, "Output directory")->required();
  fuse->add_option("--image", fu.image, "Camera image (PNG, JPEG, ...)");
  fuse->add_option("--segmentation", fu.segmentation, "Back end: files (class image from any model), ground-truth "
                   "(a sylva class image), opencv-dnn (--model); a sequence defaults to ground-truth")
      ->check(CLI::IsMember({"files", "ground-truth", "opencv-dnn"}))
      ->capture_default_str();
  fuse->add_option("--labels", fu.labels, "Class image, 8-bit (files: model ids mapped by --class-map; ground-truth: sylva ids)");
  fuse->add_option("--confidence", fu.confidence, "Confidence image, 8-bit, 255 = 1.0 (files; default 1.0)");
  fuse->add_option("--class-map", fu.class_map, "YAML 'to_sylva: {model id: sylva id}', e.g. data/classes/rellis3d.yaml");
  fuse->add_option("--model", fu.model, "opencv-dnn: model file (.onnx .t7 .caffemodel .pb .weights)");
  fuse->add_option("--model-config", fu.model_config, "opencv-dnn: model config (.prototxt .pbtxt .cfg) where needed");
  fuse->add_option("--input-size", fu.input_size, "opencv-dnn: fixed inference resolution WxH (§V-B)")->capture_default_str();
  fuse->add_option("--intrinsics", fu.intrinsics, "Camera: text 'fx fy cx cy' (RELLIS camera_info.txt) or YAML fx fy cx cy [width height distortion]");
  fuse->add_option("--distortion", fu.distortion, "Plumb-bob k1,k2,p1,p2,k3 (overrides the intrinsics file)");
  fuse->add_option("--extrinsic", fu.extrinsic, "T_camera_lidar: YAML q {w x y z} + t {x y z} (RELLIS transforms.yaml) or T: [x y z qx qy qz qw]");
  fuse->add_flag("--invert-extrinsic", fu.invert_extrinsic, "The file holds T_lidar_camera (RELLIS-3D: use the inverse)");
  fuse->add_option("--config", fu.config, "YAML overriding the fusion defaults (min_confidence, occlusion, footprint_deg, ...)");
  fuse->add_option("--overlay-colour", fu.overlay_colour, "Overlay points coloured by fused class or by range")
      ->check(CLI::IsMember({"class", "range"}))
      ->capture_default_str();
  fuse->add_option("--frames", fu.frames, "Sequence: only the first N camera frames")->check(CLI::NonNegativeNumber);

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
    std::cerr << "sylva: error: a command is required: info, convert, simulate, odometry, map, train, classify, fuse, grid, run or eval (run 'sylva --help')\n";
    return 2;
  }
  try {
    if (*info) return run_info(info_input, info_labels, info_meta, info_json);
    if (*convert) return run_convert(conv);
    if (*eval_traj) return run_eval_trajectory(ev);
    if (*fuse) {
      fu.progress = !quiet && (progress || isatty(2));
      return sylva::app::run_fuse(fu);
    }
    if (*map) {
      mp.progress = !quiet && (progress || isatty(2));
      return sylva::app::run_map(mp);
    }
    if (*train) {
      tr.progress = !quiet && (progress || isatty(2));
      return sylva::app::run_train(tr);
    }
    if (*classify) {
      cl.progress = !quiet && (progress || isatty(2));
      return sylva::app::run_classify(cl);
    }
    if (*label_transfer) {
      lt.progress = !quiet && (progress || isatty(2));
      return sylva::app::run_label_transfer(lt);
    }
    if (*grid) {
      gr.progress = !quiet && (progress || isatty(2));
      return sylva::app::run_grid(gr);
    }
    if (*run) {
      rn.progress = !quiet && (progress || isatty(2));
      return sylva::app::run_run(rn);
    }
    if (*odometry) {
      od.progress = !quiet && (progress || isatty(2));
      return sylva::app::run_odometry(od);
    }
    if (*view) return sylva::app::run_view(vw);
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
