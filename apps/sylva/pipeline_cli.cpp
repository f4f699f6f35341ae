#include "pipeline_cli.hpp"

#include <cstdio>
#include <sstream>

#include "interrupt.hpp"
#include "print.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/learning/classifier.hpp"
#include "sylva/learning/train.hpp"

namespace sylva::app {
using pipeline::Command;

namespace {

// INPUT, --out, --config, --frames and the reader options every pipeline command takes.
CLI::App* add_common(CLI::App& app, const char* name, const char* help, const char* input_help, PipelineArgs& a) {
  CLI::App* c = app.add_subcommand(name, help);
  pipeline::SystemRequest& r = a.request;
  c->add_option("INPUT", r.input, input_help)->required();
  c->add_option("--out", r.out, "Output directory")->required();
  c->add_option("--config", a.config, "YAML overriding the defaults, one section per module (sylva config prints them all)");
  c->add_option("--frames", r.max_frames, "Process only the first N scans (0: all)");
  c->add_option("--lidar-topic", r.source.lidar_topic, "Bag: PointCloud2 topic (default: the only one)");
  c->add_option("--imu-topic", r.source.imu_topic, "Bag: Imu topic (default: the only one)");
  c->add_option("--meta", r.source.ouster_metadata, "Ouster pcap: sensor metadata .json (default: found beside it)");
  c->add_option("--sensor", r.source.ouster_sensor, "Ouster pcap of several sensors: lidar UDP port, serial number or IPv4 address");
  c->add_option("--T-base-lidar", a.T_base_lidar, "LiDAR pose in the base frame 'x y z qx qy qz qw' (overrides the source's)");
  c->add_flag("--no-eval", a.no_eval, "No evaluation against the simulator's truth (what a robot runs)");
  return c;
}

constexpr const char* kAnyInput =
    "sylva sequence, KITTI sequence directory, ROS 2 bag (.mcap, rosbag2 dir), Ouster .pcap";
constexpr const char* kAnyInputOrScan =
    "sylva sequence, KITTI sequence directory, ROS 2 bag, Ouster .pcap, or one scan (.ply .pcd .las KITTI .bin)";

void add_poses(CLI::App* c, PipelineArgs& a, const char* help) { c->add_option("--poses", a.request.poses, help); }
void add_model(CLI::App* c, PipelineArgs& a) {
  c->add_option("--model", a.request.model, "Trained traversability model (default: models/traversability.pt)");
}

void add_odometry_run(CLI::App& app, PipelineArgs& a, PipelineCommands& pc) {
  pipeline::SystemRequest& r = a.request;
  pc.odometry = add_common(app, "odometry", "LiDAR-inertial odometry (D4.4 §2): trajectory.tum, frames.csv + report.json", kAnyInput, a);
  pc.odometry->add_flag("--no-imu", a.no_imu, "Plain LiDAR odometry: constant-velocity prediction, no gravity term");
  pc.odometry->add_option("--mcap", r.mcap, "Also write Odometry, Path and /tf as a ROS 2 MCAP bag");
  pc.run = add_common(app, "run", "The full system (D4.4 Fig. 2, Overcoming Nature Fig. 4) on threads + report.json", kAnyInput, a);
  add_poses(pc.run, a, "odometry (sylva's LIO), gt (the simulator's) or a TUM file of base poses");
  pc.run->add_option("--scores", r.scores, "model (the traversability network) or labels (the simulator's classes)")
      ->check(CLI::IsMember({"auto", "model", "labels"}));
  add_model(pc.run, a);
  pc.run->add_flag("--no-imu", a.no_imu, "LiDAR-only odometry");
  pc.run->add_flag("--no-grid", a.no_grid, "Skip the semantic grid (Overcoming Nature)");
  pc.run->add_flag("--no-camera", a.no_camera, "Skip camera fusion: the grid takes the network's classes");
  pc.run->add_option("--mcap", r.mcap, "Also write the results as ROS 2 messages in an MCAP file (Odometry, /tf, Path, traversability PointCloud2, GridMap)");
  pc.run->add_option("--queue", a.queue, "Frames each queue between stages holds at most (default: runner.queue_capacity)")
      ->check(CLI::PositiveNumber);
}

void add_classify_map_grid(CLI::App& app, PipelineArgs& a, PipelineCommands& pc) {
  pipeline::SystemRequest& r = a.request;
  pc.classify = add_common(app, "classify", "Per-point traversability scores + 4-class labels (D4.4 §3) + report.json",
                           kAnyInputOrScan, a);
  add_model(pc.classify, a);
  pc.map = add_common(app, "map", "VDB occupancy + traversability map (D4.4 §4): map.vdb, map.ply + report.json", kAnyInput, a);
  add_poses(pc.map, a, "odometry (sylva's LIO), gt (the simulator's) or a TUM file of base poses");
  pc.map->add_option("--scores", r.scores, "labels (the simulator's classes, where the scans have them), model (the network) or none")
      ->check(CLI::IsMember({"auto", "model", "labels", "none"}));
  add_model(pc.map, a);
  pc.grid = add_common(app, "grid", "Semantic-geometric grid (Overcoming Nature §IV): layers, merged map + report.json", kAnyInput, a);
  add_poses(pc.grid, a, "odometry (sylva's LIO), gt (the simulator's) or a TUM file of base poses");
  pc.grid->add_option("--semantics", r.semantics, "labels (the simulator's), camera (image-LiDAR fusion) or geometry (none)")
      ->check(CLI::IsMember({"auto", "labels", "camera", "geometry"}));
}

void add_fuse(CLI::App& app, PipelineArgs& a, PipelineCommands& pc) {
  pipeline::SourceOptions::Camera& cam = a.request.source.camera;
  CLI::App* f = pc.fuse = add_common(app, "fuse", "Image-LiDAR semantic fusion (Overcoming Nature §IV-A): fused.ply + overlay.png + report.json",
                                     kAnyInputOrScan, a);
  add_poses(f, a, "gt (the simulator's, default where it exists), odometry, none or a TUM file");
  f->add_option("--image", cam.image, "Camera image of a single scan (PNG, JPEG, ...)");
  f->add_option("--segmentation", a.segmentation, "Back end: files (class image from any model), ground-truth "
                "(a sylva class image), opencv-dnn (--model); a sequence defaults to ground-truth")
      ->check(CLI::IsMember({"files", "ground-truth", "opencv-dnn"}));
  f->add_option("--labels", cam.labels, "Class image, 8-bit (files: model ids mapped by --class-map; ground-truth: sylva ids)");
  f->add_option("--confidence", cam.confidence, "Confidence image, 8-bit, 255 = 1.0 (files; default 1.0)");
  f->add_option("--class-map", a.class_map, "YAML 'to_sylva: {model id: sylva id}', e.g. data/classes/rellis3d.yaml");
  f->add_option("--model", a.dnn_model, "opencv-dnn: model file (.onnx .t7 .caffemodel .pb .weights)");
  f->add_option("--model-config", a.dnn_model_config, "opencv-dnn: model config (.prototxt .pbtxt .cfg) where needed");
  f->add_option("--input-size", a.input_size, "opencv-dnn: fixed inference resolution WxH (§V-B), default 512x512");
  f->add_option("--intrinsics", cam.intrinsics, "Camera: text 'fx fy cx cy' (RELLIS camera_info.txt) or YAML fx fy cx cy [width height distortion]");
  f->add_option("--distortion", cam.distortion, "Plumb-bob k1,k2,p1,p2,k3 (overrides the intrinsics file)");
  f->add_option("--extrinsic", cam.extrinsic, "T_camera_lidar: YAML q {w x y z} + t {x y z} (RELLIS transforms.yaml) or T: [x y z qx qy qz qw]");
  f->add_flag("--invert-extrinsic", cam.invert_extrinsic, "The file holds T_lidar_camera (RELLIS-3D: use the inverse)");
  f->add_option("--overlay-colour", a.request.overlay_colour, "Overlay points coloured by fused class or by range")
      ->check(CLI::IsMember({"class", "range"}))
      ->capture_default_str();
}

void add_learning(CLI::App& app, PipelineArgs& a, PipelineCommands& pc) {
  pipeline::LabelTransferRequest& t = a.transfer;
  pc.label_transfer = app.add_subcommand("label-transfer", "Labels of an aggregated labelled cloud onto a recording's raw scans by their poses (D4.4 §3)");
  pc.label_transfer->add_option("CLOUD", t.cloud, "Aggregated labelled cloud, world frame (PLY/PCD/LAS with labels)")->required();
  pc.label_transfer->add_option("INPUT", t.input, kAnyInput)->required();
  pc.label_transfer->add_option("--out", t.out, "Output directory: labels/NNNNNN.bin (uint16 per point), report.json")->required();
  pc.label_transfer->add_option("--poses", t.poses, "gt (the simulator's) or a TUM file of base poses")->capture_default_str();
  pc.label_transfer->add_option("--max-distance", t.max_distance, "Nearest-neighbour distance limit (m)")->capture_default_str();
  pc.label_transfer->add_option("--frames", t.max_frames, "Only the first N scans");
  pc.train = app.add_subcommand("train", "Train the sparse traversability network (D4.4 §3): model.pt + log.csv");
  pc.train->add_option("--train", a.train, "Training sylva sequences");
  pc.train->add_option("--val", a.val, "Validation sylva sequences (held out by sequence)");
  pc.train->add_option("--out", a.train_out, "Output directory");
  pc.train->add_option("--config", a.config, "YAML with network: and train: sections overriding the defaults");
  pc.train->add_option("--iterations", a.iterations, "Training iterations (scans)")->check(CLI::NonNegativeNumber);
  pc.train->add_flag("--resume", a.resume, "Continue from --out's checkpoint");
  pc.train->add_flag("--summary", a.summary, "Print the network's parameters and their count");
}

// The config file, then what the flags say.
void finish_request(PipelineArgs& a, Command command) {
  pipeline::SystemRequest& r = a.request;
  r.command = command;
  r.config = pipeline::load_system_config(a.config);
  if (!a.T_base_lidar.empty()) r.source.T_base_lidar = pipeline::parse_pose(a.T_base_lidar);
  r.use_imu = !a.no_imu;
  r.grid = !a.no_grid;
  r.camera = !a.no_camera;
  r.evaluate = !a.no_eval;
  if (a.queue > 0) r.config.runner.queue_capacity = std::size_t(a.queue);
  if (command != Command::Fuse) return;
  fusion::SegmentationConfig& s = r.config.segmentation;
  const bool single = io::detect_kind(r.input) != io::FileKind::SylvaSequence;
  // A single scan's class image comes from some model (files); a sequence has the simulator's.
  if (!a.segmentation.empty()) s.backend = a.segmentation;
  else if (single) s.backend = "files";
  if (!a.class_map.empty()) s.class_map = a.class_map;
  if (!a.dnn_model.empty()) s.dnn.model = a.dnn_model;
  if (!a.dnn_model_config.empty()) s.dnn.model_config = a.dnn_model_config;
  if (!a.input_size.empty()) {
    int w = 0, h = 0;
    char x = 0;
    std::istringstream in(a.input_size);
    if (!(in >> w >> x >> h) || x != 'x' || w <= 0 || h <= 0) throw Error("--input-size must be WxH, e.g. 512x512", a.input_size);
    s.dnn.input_width = w, s.dnn.input_height = h;
  }
  r.source.camera.labels_are_sylva = s.backend == "ground-truth";
  if (single && r.source.camera.image.empty()) throw Error("fuse needs --image for a single scan");
  if (single && s.backend != "opencv-dnn" && r.source.camera.labels.empty())
    throw Error("--segmentation " + s.backend + " needs --labels (the class image)");
}

int run_train(PipelineArgs& a) {
  const pipeline::SystemConfig cfg = pipeline::load_system_config(a.config);
  if (a.summary) {
    std::printf("%s", learning::Classifier(cfg.network).summary().c_str());
    if (a.train.empty()) return 0;
  }
  if (a.train.empty()) throw Error("--train needs at least one sequence");
  if (a.train_out.empty()) throw Error("--out is required for training");
  learning::TrainRun run;
  run.train_sequences = a.train;
  run.val_sequences = a.val;
  run.out_dir = a.train_out;
  run.resume = a.resume;
  run.net = cfg.network;
  run.train = cfg.train;
  if (a.iterations > 0) run.train.iterations = a.iterations;
  const learning::TrainResult r = learning::train(run);
  const nlohmann::json rep = {{"iterations", r.iterations}, {"first_loss", r.first_loss}, {"last_loss", r.last_loss},
                              {"seconds", r.seconds}, {"best_val_miou", r.best_val_miou},
                              {"val", {{"miou", r.val.miou()}, {"traversability_accuracy", r.val.traversability_accuracy()},
                                       {"ece", r.val.ece()}}},
                              {"calibration", {{"ece_before", r.calibration.ece_before},
                                               {"ece_after", r.calibration.ece_after},
                                               {"temperature", r.calibration.temperature}}},
                              {"train_sequences", a.train}, {"val_sequences", a.val}};
  write_file_atomic(a.train_out + "/train_report.json", rep.dump(2) + "\n");
  std::printf("sylva train: %d iterations in %.1f s, loss %.4f -> %.4f, best val mIoU %.1f -> %s/model.pt\n", r.iterations,
              r.seconds, r.first_loss, r.last_loss, r.best_val_miou, a.train_out.c_str());
  return 0;
}

pipeline::SystemCallbacks callbacks(const char* name, bool progress, const InterruptGuard& interrupt) {
  pipeline::SystemCallbacks cb;
  cb.warning = [](const std::string& w) { std::fprintf(stderr, "sylva: warning: %s\n", w.c_str()); };
  cb.note = [](const std::string& n) { std::fprintf(stderr, "sylva: note: %s\n", n.c_str()); };
  if (progress) cb.progress = [name](std::size_t k, std::size_t n) { std::fprintf(stderr, "\r%s: frame %zu/%zu", name, k, n); };
  cb.stop = &interrupt.stop();
  return cb;
}

}  // namespace

PipelineCommands add_pipeline_commands(CLI::App& app, PipelineArgs& a) {
  PipelineCommands pc;
  add_odometry_run(app, a, pc);
  add_classify_map_grid(app, a, pc);
  add_fuse(app, a, pc);
  add_learning(app, a, pc);
  return pc;
}

int run_pipeline_command(const PipelineCommands& pc, PipelineArgs& a, bool progress) {
  if (*pc.train) return run_train(a);  // training has its own loop (learning::train)
  const InterruptGuard interrupt;
  if (*pc.label_transfer) {
    const nlohmann::json r = pipeline::run_label_transfer(a.transfer, callbacks("label-transfer", progress, interrupt));
    if (progress) std::fprintf(stderr, "\n");
    print_label_transfer(r, a.transfer.out);
    return 0;
  }
  const std::pair<CLI::App*, Command> commands[] = {{pc.odometry, Command::Odometry}, {pc.classify, Command::Classify},
                                                    {pc.fuse, Command::Fuse},         {pc.map, Command::Map},
                                                    {pc.grid, Command::Grid},         {pc.run, Command::Run}};
  for (const auto& [app, command] : commands) {
    if (!*app) continue;
    finish_request(a, command);
    const nlohmann::json report = pipeline::run_command(a.request, callbacks(to_string(command), progress, interrupt));
    if (progress) std::fprintf(stderr, "\n");
    print_summary(command, report, a.request.out);
    return 0;
  }
  return -1;
}

}  // namespace sylva::app
