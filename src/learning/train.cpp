#include "sylva/learning/train.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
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

struct Scan {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint16_t> labels;
};

Scan load_scan(const std::pair<std::string, int>& f) {
  const PointCloud cloud = io::read_sequence_scan(f.first, f.second).cloud;
  if (!cloud.has_label()) throw Error("training scan has no labels", io::sequence_scan_path(f.first, f.second));
  return {to_float_points(cloud), cloud.label};
}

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

eval::ClassificationMetrics validate(Classifier::Impl& impl, const std::vector<std::pair<std::string, int>>& frames) {
  impl.net->eval();
  impl.refold();
  eval::ClassificationMetrics m;
  for (const auto& f : frames) {
    const Scan s = load_scan(f);
    const Classification c = predict(impl, s.points);
    std::vector<std::uint8_t> truth(s.labels.size());
    std::vector<float> target(s.labels.size(), std::nanf(""));
    for (std::size_t i = 0; i < truth.size(); ++i) {
      truth[i] = std::isfinite(c.score[i]) ? label4_from_sylva(s.labels[i]) : std::uint8_t(kIgnore);  // in the range gate
      if (const auto t = traversability_target(s.labels[i]); t && std::isfinite(c.score[i])) target[i] = *t;
    }
    m.add_labels(truth, c.label);
    m.add_traversability(target, c.score);
  }
  impl.net->train();
  return m;
}

}  // namespace

std::vector<std::pair<std::string, int>> sequence_frames(const std::vector<std::string>& dirs, int stride) {
  std::vector<std::pair<std::string, int>> frames;
  for (const auto& d : dirs) {
    const io::SequenceMeta meta = io::read_sequence_meta(d);
    for (int i = 0; i < meta.frames; i += std::max(1, stride)) frames.emplace_back(d, i);
  }
  return frames;
}

TrainResult train(const TrainRun& run) {
  configure_threads();
  const auto t0 = std::chrono::steady_clock::now();
  const auto train_frames = sequence_frames(run.train_sequences, run.train.frame_stride);
  if (train_frames.empty()) throw Error("no training scans", run.out_dir);
  std::vector<std::pair<std::string, int>> val_frames;
  {
    const auto all = sequence_frames(run.val_sequences, 1);
    const std::size_t n = std::min<std::size_t>(all.size(), std::size_t(std::max(0, run.train.val_scans)));
    for (std::size_t j = 0; j < n; ++j) val_frames.push_back(all[j * all.size() / n]);
  }
  fs::create_directories(run.out_dir);
  const std::string ckpt = run.out_dir + "/checkpoint.pt", opt_path = run.out_dir + "/optimizer.pt",
                    state_path = run.out_dir + "/state.json", best_path = run.out_dir + "/model.pt";

  Classifier model(run.net);
  int start = 0;
  double best = -1;
  const bool resuming = run.resume && fs::exists(state_path);
  if (resuming) {
    model = Classifier::load(ckpt);
    const auto st = nlohmann::json::parse(std::ifstream(state_path));
    start = st.at("iteration");
    best = st.at("best_val_miou");
  }
  Classifier::Impl& m = model.impl();
  m.net->train();
  torch::optim::AdamW opt(m.net->parameters(),
                          torch::optim::AdamWOptions(run.train.lr).weight_decay(run.train.weight_decay));
  if (resuming) torch::load(opt, opt_path);

  std::mt19937 rng(run.train.seed + unsigned(start));
  std::uniform_int_distribution<std::size_t> pick(0, train_frames.size() - 1);
  std::ofstream log(run.out_dir + "/log.csv", start > 0 ? std::ios::app : std::ios::trunc);
  if (start == 0) log << "iteration,loss,val_miou,val_traversability_accuracy,seconds\n";
  TrainResult result;
  std::vector<double> losses;
  double ema = 0, last_miou = std::nan("");
  const int end = run.train.iterations;
  for (int it = start; it < end; ++it) {
    Scan s = load_scan(train_frames[pick(rng)]);
    augment(s.points, s.labels, run.train, rng);
    NetInput in = prepare(s.points, s.labels.data(), m.cfg, m.net->levels());
    if (in.vox.size() < 2) continue;
    const torch::Tensor out = m.net->forward(in.feats, in.pyramid);
    const torch::Tensor loss = loss_of(out, in.vox, run.train.sem_weight);
    opt.zero_grad();
    loss.backward();
    opt.step();
    const double l = loss.item<double>();
    losses.push_back(l);
    ema = losses.size() == 1 ? l : 0.95 * ema + 0.05 * l;
    const bool last = it + 1 == end;
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::string val_cols = ",";
    if ((run.train.val_every > 0 && (it + 1) % run.train.val_every == 0) || last) {
      if (!val_frames.empty()) {
        result.val = validate(m, val_frames);
        last_miou = result.val.miou();
        val_cols = std::to_string(last_miou) + "," + std::to_string(result.val.traversability_accuracy());
        if (last_miou > best) {
          best = last_miou;
          model.save(best_path);
        }
      } else if (best < 0) {
        model.save(best_path);
      }
      model.save(ckpt);
      torch::save(opt, opt_path + ".tmp");  // temp + rename: a kill mid-save keeps the last state
      std::filesystem::rename(opt_path + ".tmp", opt_path);
      write_file_atomic(state_path, nlohmann::json{{"iteration", it + 1}, {"best_val_miou", best}}.dump(2) + "\n");
    }
    log << it + 1 << "," << l << "," << val_cols << "," << secs << "\n";
    if (run.progress) {
      std::fprintf(stderr, "\rtrain %d/%d  loss %.4f  val mIoU %.1f  %.2f it/s   ", it + 1, end, ema, last_miou,
                   double(it + 1 - start) / secs);
      if (last) std::fprintf(stderr, "\n");
    }
  }
  result.iterations = int(losses.size());
  if (!losses.empty()) {
    const std::size_t w = std::max<std::size_t>(1, losses.size() / 10);
    for (std::size_t i = 0; i < w; ++i) result.first_loss += losses[i] / double(w);
    for (std::size_t i = losses.size() - w; i < losses.size(); ++i) result.last_loss += losses[i] / double(w);
  }
  result.best_val_miou = best;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!fs::exists(best_path)) model.save(best_path);
  return result;
}

}  // namespace sylva::learning
