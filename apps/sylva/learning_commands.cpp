#include "learning_commands.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "report_util.hpp"
#include "scan_poses.hpp"
#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/learning/classifier.hpp"
#include "sylva/learning/label_transfer.hpp"
#include "sylva/learning/labels.hpp"
#include "sylva/learning/train.hpp"
#include "sylva/map/scan_input.hpp"

namespace sylva::app {
namespace fs = std::filesystem;

namespace {
struct LearningConfig {  // --config YAML: net + train sections
  learning::NetConfig net;
  learning::TrainConfig train;
  template <class V>
  void visit(V& v) { v("net", net); v("train", train); }
};
}  // namespace

int run_train(const TrainArgs& a) {
  LearningConfig cfg;
  if (!a.config.empty()) cfg = load_config<LearningConfig>(a.config);
  if (a.summary) {
    std::printf("%s", learning::Classifier(cfg.net).summary().c_str());
    if (a.train.empty()) return 0;
  }
  if (a.train.empty()) throw Error("--train needs at least one sequence");
  if (a.out.empty()) throw Error("--out is required for training");
  learning::TrainRun run;
  run.train_sequences = a.train;
  run.val_sequences = a.val;
  run.out_dir = a.out;
  run.resume = a.resume;
  run.progress = a.progress;
  run.net = cfg.net;
  run.train = cfg.train;
  if (a.iterations > 0) run.train.iterations = a.iterations;
  const learning::TrainResult r = learning::train(run);
  nlohmann::json rep = {{"iterations", r.iterations}, {"first_loss", r.first_loss}, {"last_loss", r.last_loss},
                        {"seconds", r.seconds}, {"best_val_miou", r.best_val_miou},
                        {"val", {{"miou", r.val.miou()}, {"traversability_accuracy", r.val.traversability_accuracy()}}},
                        {"train_sequences", a.train}, {"val_sequences", a.val}};
  write_file_atomic(a.out + "/train_report.json", rep.dump(2) + "\n");
  std::printf("sylva train: %d iterations in %.1f s, loss %.4f -> %.4f, best val mIoU %.1f -> %s/model.pt\n",
              r.iterations, r.seconds, r.first_loss, r.last_loss, r.best_val_miou, a.out.c_str());
  return 0;
}

int run_classify(const ClassifyArgs& a) {
  const learning::Classifier clf = learning::Classifier::load(a.model);
  if (!io::is_sequence_dir(a.input)) throw Error("not a sylva sequence", a.input);
  const io::SequenceMeta meta = io::read_sequence_meta(a.input);
  const int n = a.frames > 0 ? std::min(a.frames, meta.frames) : meta.frames;
  fs::create_directories(fs::path(a.out) / "scores");
  fs::create_directories(fs::path(a.out) / "labels");
  learning::Metrics metrics;
  std::vector<double> total, vox, net;
  std::size_t points = 0;
  for (int k = 0; k < n; ++k) {
    const PointCloud scan = io::read_sequence_scan(a.input, k).cloud;
    const learning::Classification c = clf.classify(scan);
    total.push_back(c.total_ms), vox.push_back(c.voxelize_ms + c.maps_ms), net.push_back(c.network_ms + c.scores_ms);
    points += scan.size();
    char name[32];
    std::snprintf(name, sizeof name, "%06d.bin", k);
    write_file_atomic((fs::path(a.out) / "scores" / name).string(),
                      std::string_view(reinterpret_cast<const char*>(c.score.data()), c.score.size() * sizeof(float)));
    write_file_atomic((fs::path(a.out) / "labels" / name).string(),
                      std::string_view(reinterpret_cast<const char*>(c.label.data()), c.label.size()));
    if (scan.has_label()) {
      std::vector<std::uint8_t> truth(scan.size(), learning::kIgnore);
      std::vector<float> target(scan.size(), std::nanf(""));
      for (std::size_t i = 0; i < scan.size(); ++i) {
        if (!std::isfinite(c.score[i])) continue;  // outside the range gate
        truth[i] = learning::label4_from_sylva(scan.label[i]);
        if (const auto t = learning::traversability_target(scan.label[i])) target[i] = *t;
      }
      metrics.add_labels(truth, c.label);
      metrics.add_traversability(target, c.score);
    }
    if (a.progress) std::fprintf(stderr, "\rclassify %d/%d  %.1f ms   ", k + 1, n, c.total_ms);
  }
  if (a.progress) std::fprintf(stderr, "\n");
  nlohmann::json iou;
  for (int c = 0; c < 4; ++c) iou[learning::label4_name(c)] = metrics.iou(c);
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json rep = {
      {"input", a.input}, {"model", a.model}, {"scans", n}, {"points", points},
      {"parameters", clf.parameter_count()},
      {"classification", {{"miou", num(metrics.miou())}, {"iou", iou}}},
      {"traversability_accuracy", num(metrics.traversability_accuracy())},
      {"timing_ms", {{"total", stats_ms(total)}, {"voxelize_and_maps", stats_ms(vox)}, {"network", stats_ms(net)}}},
      {"peak_rss_mb", peak_rss_mb()}};
  write_file_atomic((fs::path(a.out) / "report.json").string(), rep.dump(2) + "\n");
  std::printf("sylva classify: %d scans, mIoU %.1f, traversability accuracy %.1f %%, %.1f ms/scan -> %s\n", n,
              metrics.miou(), metrics.traversability_accuracy(), rep["timing_ms"]["total"].value("mean", 0.0),
              a.out.c_str());
  return 0;
}

int run_label_transfer(const LabelTransferArgs& a) {
  if (!(a.max_distance > 0)) throw Error("--max-distance must be positive");
  const PointCloud aggregate = io::read_cloud(a.cloud).cloud;
  if (!aggregate.has_label()) throw Error("the aggregated cloud has no per-point labels", a.cloud);
  if (!io::is_sequence_dir(a.input)) throw Error("not a sylva sequence", a.input);
  const io::SequenceMeta meta = io::read_sequence_meta(a.input);
  const int n = a.frames > 0 ? std::min(a.frames, meta.frames) : meta.frames;
  const SE3 T_base_lidar = io::from_pose_array(meta.lidar.T_base_lidar);
  ScanPoses poses(a.input, meta, a.poses);
  const learning::LabelIndex index(aggregate, a.max_distance);
  fs::create_directories(fs::path(a.out) / "labels");
  // Agreement with the scans' own labels where they have them (the simulator's truth).
  std::uint64_t points = 0, transferred = 0, compared = 0, agree = 0;
  for (int k = 0; k < n; ++k) {
    const PointCloud scan = io::read_sequence_scan(a.input, k).cloud;
    const auto [T_start, T_end] = poses.next(scan);
    // min_range 0: every point kept, in scan order (D4.4 §3 re-deskew to the world frame).
    const map::WorldScan w = map::world_scan(scan, T_base_lidar, T_start, T_end, 0.0);
    if (w.points.size() != scan.size()) throw Error("scan points lost on the way to the world frame", a.input);
    const std::vector<std::uint16_t> labels = index.transfer(w.points);
    char name[32];
    std::snprintf(name, sizeof name, "%06d.bin", k);
    write_file_atomic((fs::path(a.out) / "labels" / name).string(),
                      std::string_view(reinterpret_cast<const char*>(labels.data()), labels.size() * sizeof(std::uint16_t)));
    points += labels.size();
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (labels[i] == 0) continue;
      ++transferred;
      if (scan.has_label() && scan.label[i] != 0) ++compared, agree += labels[i] == scan.label[i];
    }
    if (a.progress) std::fprintf(stderr, "\rlabel-transfer %d/%d   ", k + 1, n);
  }
  if (a.progress) std::fprintf(stderr, "\n");
  const auto ratio = [](std::uint64_t x, std::uint64_t y) { return y ? nlohmann::json(double(x) / double(y)) : nlohmann::json(nullptr); };
  nlohmann::json rep = {{"cloud", a.cloud}, {"input", a.input}, {"poses", a.poses}, {"max_distance_m", a.max_distance},
                        {"scans", n}, {"points", points}, {"aggregate_points", aggregate.size()},
                        {"label_transfer", {{"coverage", ratio(transferred, points)},
                                            {"agreement", ratio(agree, compared)}, {"points_compared", compared}}}};
  write_file_atomic((fs::path(a.out) / "report.json").string(), rep.dump(2) + "\n");
  std::printf("sylva label-transfer: %d scans, %.1f %% of points labelled", n, points ? 100.0 * double(transferred) / double(points) : 0.0);
  if (compared) std::printf(", %.2f %% agree with the scans' labels", 100.0 * double(agree) / double(compared));
  std::printf(" -> %s\n", a.out.c_str());
  return 0;
}

}  // namespace sylva::app
