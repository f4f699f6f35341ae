#include "sylva/learning/train.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>

#include <nlohmann/json.hpp>

#include "augment.hpp"
#include "classifier_impl.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/learning/labels.hpp"

namespace sylva::learning {
namespace {

namespace fs = std::filesystem;
using Frames = std::vector<std::pair<std::string, int>>;

// Each sequence's extrinsic, read once (the network reads scans in the base frame, issue 20).
class Extrinsics {
 public:
  const SE3& of(const std::string& dir) {
    auto it = T_.find(dir);
    if (it == T_.end()) it = T_.emplace(dir, io::from_pose_array(io::read_sequence_meta(dir).lidar.T_base_lidar)).first;
    return it->second;
  }

 private:
  std::map<std::string, SE3> T_;
};

TrainScan load_scan(const std::pair<std::string, int>& f, Extrinsics& ext) {
  PointCloud cloud = io::read_sequence_scan(f.first, f.second).cloud;
  if (!cloud.has_label()) throw Error("training scan has no labels", io::sequence_scan_path(f.first, f.second));
  TrainScan s;
  s.points.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) s.points[i] = cloud.xyz[i].cast<float>();
  s.labels = std::move(cloud.label);
  s.rings = std::move(cloud.ring);
  s.T_base_lidar = ext.of(f.first);
  return s;
}

// The scan as inference reads it (Classifier::classify with the sequence's extrinsic).
NetPoints eval_points(const TrainScan& s, const NetConfig& cfg) { return net_points(s.points, s.T_base_lidar, cfg); }

// BCE on the traversability logit (soft targets) + weighted CE on the classes, over labelled voxels.
torch::Tensor loss_of(const torch::Tensor& out, const VoxelScan& v, double sem_weight) {
  const auto n = long(v.size());
  const torch::Tensor target = torch::from_blob(const_cast<float*>(v.target.data()), {n}, torch::kFloat32);
  const torch::Tensor label = torch::from_blob(const_cast<std::uint8_t*>(v.label.data()), {n}, torch::kUInt8)
                                  .to(torch::kLong);
  const torch::Tensor has_target = torch::isfinite(target);
  torch::Tensor loss = torch::zeros({}, torch::kFloat32);
  if (has_target.any().item<bool>())
    loss = torch::binary_cross_entropy_with_logits(out.select(1, 0).masked_select(has_target),
                                                   target.masked_select(has_target));
  if (sem_weight > 0 && (label != kIgnore).any().item<bool>())
    loss = loss + sem_weight * torch::nn::functional::cross_entropy(
                                   out.slice(1, 1), label,
                                   torch::nn::functional::CrossEntropyFuncOptions().ignore_index(kIgnore));
  return loss;
}

// Per point of a labelled scan: 4-class truth and traversability target inside the range gate.
void truth_of(const TrainScan& s, const Classification& c, std::vector<std::uint8_t>& truth, std::vector<float>& target) {
  truth.assign(s.labels.size(), kIgnore);
  target.assign(s.labels.size(), std::nanf(""));
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!std::isfinite(c.score[i])) continue;  // outside the range gate
    truth[i] = label4_from_sylva(s.labels[i]);
    if (const auto t = traversability_target(s.labels[i])) target[i] = *t;
  }
}

eval::ClassificationMetrics validate(Classifier::Impl& impl, const Frames& frames, Extrinsics& ext) {
  impl.net->eval();
  impl.refold();
  eval::ClassificationMetrics m;
  std::vector<std::uint8_t> truth;
  std::vector<float> target;
  for (const auto& f : frames) {
    const TrainScan s = load_scan(f, ext);
    const Classification c = predict(impl, eval_points(s, impl.cfg));
    truth_of(s, c, truth, target);
    m.add_labels(truth, c.label);
    m.add_traversability(target, c.score);
  }
  impl.net->train();
  return m;
}

// Mean soft-target BCE of sigmoid(l / T) over (logit, target) pairs.
double nll(const std::vector<std::pair<float, float>>& lt, double T) {
  double s = 0;
  for (const auto& [l, t] : lt) {
    const double z = l / T;  // -t log s(z) - (1 - t) log(1 - s(z)), stable
    s += std::max(z, 0.0) - z * t + std::log1p(std::exp(-std::abs(z)));
  }
  return lt.empty() ? 0.0 : s / double(lt.size());
}

double ece_at(const std::vector<std::pair<float, float>>& lt, double T) {
  std::vector<float> target, score;
  for (const auto& [l, t] : lt) target.push_back(t), score.push_back(float(1.0 / (1.0 + std::exp(-l / T))));
  eval::ClassificationMetrics m;
  m.add_traversability(target, score);
  return m.ece();
}

// Temperature scaling (issue 20): the ECE of the score on the validation scans; above `max_ece`,
// the temperature minimising the soft-target BCE (golden section on log T in [0.2, 10]).
Calibration calibrate(Classifier::Impl& impl, const Frames& frames, double max_ece, Extrinsics& ext) {
  impl.net->eval();
  impl.refold();
  impl.cfg.temperature = 1.0;
  std::vector<std::pair<float, float>> lt;
  std::vector<std::uint8_t> truth;
  std::vector<float> target, logits;
  for (const auto& f : frames) {
    const TrainScan s = load_scan(f, ext);
    const Classification c = predict(impl, eval_points(s, impl.cfg), &logits);
    truth_of(s, c, truth, target);
    for (std::size_t i = 0; i < target.size(); ++i)
      if (std::isfinite(target[i]) && std::isfinite(logits[i])) lt.emplace_back(logits[i], target[i]);
  }
  Calibration r;
  r.ece_before = r.ece_after = ece_at(lt, 1.0);
  if (r.ece_before > max_ece) {
    const double g = (std::sqrt(5.0) - 1) / 2;
    double a = std::log(0.2), b = std::log(10.0);
    for (int it = 0; it < 40; ++it) {
      const double c = b - g * (b - a), d = a + g * (b - a);
      if (nll(lt, std::exp(c)) < nll(lt, std::exp(d))) b = d;
      else a = c;
    }
    r.temperature = std::exp(0.5 * (a + b));
    r.ece_after = ece_at(lt, r.temperature);
  }
  impl.cfg.temperature = r.temperature;
  impl.net->train();
  return r;
}

double lr_at(const TrainConfig& c, int it) {
  if (c.lr_schedule == "constant") return c.lr;
  if (c.lr_schedule != "cosine") throw Error("train.lr_schedule must be constant or cosine", c.lr_schedule);
  const double f = double(it) / std::max(1, c.iterations);
  return c.lr_min + 0.5 * (c.lr - c.lr_min) * (1 + std::cos(std::numbers::pi * std::min(f, 1.0)));
}

struct Paths {
  std::string ckpt, opt, state, best, log;
  explicit Paths(const std::string& d)
      : ckpt(d + "/checkpoint.pt"), opt(d + "/optimizer.pt"), state(d + "/state.json"), best(d + "/model.pt"),
        log(d + "/log.csv") {}
};

Frames spread(const Frames& all, int n) {
  Frames out;
  const std::size_t k = std::min<std::size_t>(all.size(), std::size_t(std::max(0, n)));
  for (std::size_t j = 0; j < k; ++j) out.push_back(all[j * all.size() / k]);
  return out;
}

// One training run's state between iterations.
struct Run {
  const TrainRun& cfg;
  Paths paths;
  Frames train_frames, val_frames;
  Extrinsics ext;
  Classifier model;
  std::unique_ptr<torch::optim::AdamW> opt;
  int start = 0;
  double best = -1;
  explicit Run(const TrainRun& r) : cfg(r), paths(r.out_dir), model(r.net) {}
};

void open_run(Run& R) {
  R.train_frames = sequence_frames(R.cfg.train_sequences, R.cfg.train.frame_stride);
  if (R.train_frames.empty()) throw Error("no training scans", R.cfg.out_dir);
  R.val_frames = spread(sequence_frames(R.cfg.val_sequences, 1), R.cfg.train.val_scans);
  fs::create_directories(R.cfg.out_dir);
  const bool resuming = R.cfg.resume && fs::exists(R.paths.state);
  if (resuming) {
    R.model = Classifier::load(R.paths.ckpt);
    const auto st = nlohmann::json::parse(std::ifstream(R.paths.state));
    R.start = st.at("iteration");
    R.best = st.at("best_val_miou");
  }
  Classifier::Impl& m = R.model.impl();
  m.net->train();
  R.opt = std::make_unique<torch::optim::AdamW>(
      m.net->parameters(), torch::optim::AdamWOptions(R.cfg.train.lr).weight_decay(R.cfg.train.weight_decay));
  if (resuming) torch::load(*R.opt, R.paths.opt);
}

// One step on one augmented scan; NaN when the scan left fewer than 2 voxels.
double step(Run& R, const TrainScan& raw, std::mt19937& rng, int it) {
  const TrainConfig& tc = R.cfg.train;
  Classifier::Impl& m = R.model.impl();
  TrainScan s = raw;
  if (tc.sensor_augment) sensor_augment(s, tc.sensor, rng);
  std::vector<std::uint16_t> labels;
  const NetPoints pts = augmented_net_points(s, m.cfg, tc, tc.sensor_augment, rng, labels);
  NetInput in = prepare(pts, labels.data(), m.cfg, m.net->levels());
  if (in.vox.size() < 2) return std::nan("");
  for (auto& g : R.opt->param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr_at(tc, it));
  const torch::Tensor out = m.net->forward(in.feats, in.pyramid);
  const torch::Tensor loss = loss_of(out, in.vox, tc.sem_weight);
  R.opt->zero_grad();
  loss.backward();
  R.opt->step();
  return loss.item<double>();
}

// Validation, best model and checkpoint; returns the validation columns of log.csv.
std::string checkpoint(Run& R, int done, TrainResult& result) {
  std::string cols = ",";
  if (!R.val_frames.empty()) {
    result.val = validate(R.model.impl(), R.val_frames, R.ext);
    const double miou = result.val.miou();
    cols = std::to_string(miou) + "," + std::to_string(result.val.traversability_accuracy());
    if (miou > R.best) {
      R.best = miou;
      R.model.save(R.paths.best);
    }
  } else if (R.best < 0) {
    R.model.save(R.paths.best);
  }
  R.model.save(R.paths.ckpt);
  torch::save(*R.opt, R.paths.opt + ".tmp");  // temp + rename: a kill mid-save keeps the last state
  fs::rename(R.paths.opt + ".tmp", R.paths.opt);
  write_file_atomic(R.paths.state, nlohmann::json{{"iteration", done}, {"best_val_miou", R.best}}.dump(2) + "\n");
  return cols;
}

void finish(Run& R, const std::vector<double>& losses, TrainResult& result) {
  result.iterations = int(losses.size());
  if (!losses.empty()) {
    const std::size_t w = std::max<std::size_t>(1, losses.size() / 10);
    for (std::size_t i = 0; i < w; ++i) result.first_loss += losses[i] / double(w);
    for (std::size_t i = losses.size() - w; i < losses.size(); ++i) result.last_loss += losses[i] / double(w);
  }
  result.best_val_miou = R.best;
  if (!fs::exists(R.paths.best)) R.model.save(R.paths.best);
  if (R.val_frames.empty()) return;
  Classifier best = Classifier::load(R.paths.best);  // calibrate the shipped checkpoint, not the last one
  result.calibration = calibrate(best.impl(), R.val_frames, R.cfg.train.calibration_ece, R.ext);
  best.save(R.paths.best);
}

}  // namespace

Frames sequence_frames(const std::vector<std::string>& dirs, int stride) {
  Frames frames;
  for (const auto& d : dirs) {
    const io::SequenceMeta meta = io::read_sequence_meta(d);
    for (int i = 0; i < meta.frames; i += std::max(1, stride)) frames.emplace_back(d, i);
  }
  return frames;
}

TrainResult train(const TrainRun& run) {
  configure_threads();
  const auto t0 = std::chrono::steady_clock::now();
  Run R(run);
  open_run(R);
  std::mt19937 rng(run.train.seed + unsigned(R.start));
  std::uniform_int_distribution<std::size_t> pick(0, R.train_frames.size() - 1);
  std::ofstream log(R.paths.log, R.start > 0 ? std::ios::app : std::ios::trunc);
  if (R.start == 0) log << "iteration,loss,val_miou,val_traversability_accuracy,seconds\n";
  TrainResult result;
  std::vector<double> losses;
  double ema = 0, last_miou = std::nan("");
  const int end = run.train.iterations;
  for (int it = R.start; it < end; ++it) {
    const double l = step(R, load_scan(R.train_frames[pick(rng)], R.ext), rng, it);
    if (!std::isfinite(l)) continue;
    losses.push_back(l);
    ema = losses.size() == 1 ? l : 0.95 * ema + 0.05 * l;
    const bool last = it + 1 == end;
    std::string val_cols = ",";
    if ((run.train.val_every > 0 && (it + 1) % run.train.val_every == 0) || last) {
      val_cols = checkpoint(R, it + 1, result);
      last_miou = R.val_frames.empty() ? last_miou : result.val.miou();
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    log << it + 1 << "," << l << "," << val_cols << "," << secs << "\n";
    if (run.progress) {
      std::fprintf(stderr, "\rtrain %d/%d  loss %.4f  val mIoU %.1f  %.2f it/s   ", it + 1, end, ema, last_miou,
                   double(it + 1 - R.start) / secs);
      if (last) std::fprintf(stderr, "\n");
    }
  }
  finish(R, losses, result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace sylva::learning
