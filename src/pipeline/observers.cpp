#include "sylva/pipeline/observers.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "sylva/core/classes.hpp"
#include "sylva/core/error.hpp"
#include "sylva/eval/timing.hpp"
#include "sylva/eval/trajectory_metrics.hpp"
#include "sylva/learning/labels.hpp"
#include "sylva/odometry/deskew.hpp"

namespace sylva::pipeline {
using nlohmann::json;

void TrajectoryRecorder::observe(const Frame& f) {
  if (!f.posed) return;
  trajectory_.stamps.push_back(f.t_end);
  trajectory_.poses.push_back(f.T_end);
  if (!f.odometry) return;
  const OdometryDiagnostics& d = *f.odometry;
  if (csv_.empty())
    csv_ = "frame,time_s,points,keypoints,iterations,correspondences,threshold_m,beta,imu_used,gravity_term,ms,"
           "degenerate,translation_ratio,rotation_ratio,weak_x,weak_y,weak_z\n";
  const odometry::Degeneracy& g = d.degeneracy;
  char line[320];
  std::snprintf(line, sizeof line, "%zu,%.6f,%zu,%zu,%d,%zu,%.5f,%.6g,%d,%d,%.2f,%d,%.5f,%.5f,%.3f,%.3f,%.3f\n", f.index,
                f.t_end, f.scan.size(), d.keypoints, d.iterations, d.correspondences, d.threshold, d.beta,
                int(d.imu_used), int(d.gravity_term), f.ms[std::size_t(StageId::Odometry)], int(g.degenerate),
                g.translation_ratio(), g.rotation_ratio(), g.weak_translation.x(), g.weak_translation.y(),
                g.weak_translation.z());
  csv_ += line;
  degenerate_frames_ += g.degenerate ? 1 : 0;
  if (g.assessed) translation_ratios_.push_back(g.translation_ratio());
  covariances_.push_back(g.covariance);
  gravity_frames_ += d.gravity_term ? 1 : 0;
  iterations_ += std::size_t(std::max(d.iterations, 0));
  ++diagnosed_;
}

void TrajectoryRecorder::finish(json& report) {
  notes_.clear();
  if (diagnosed_) {
    report["imu"]["gravity_term_frames"] = gravity_frames_;
    report["icp"]["iterations_mean"] = double(iterations_) / double(diagnosed_);
    report["odometry"]["degenerate_frames"] = degenerate_frames_;
    report["odometry"]["degeneracy"] = {{"assessed_frames", translation_ratios_.size()},
                                        {"translation_ratio", eval::stats_ms(translation_ratios_)}};
  }
  if (!evaluate_ || source_.truth.scan_end_poses.empty() || trajectory_.empty()) return;
  try {
    report["odometry"].update(eval::odometry_block(io::read_tum(source_.truth.scan_end_poses), trajectory_));
  } catch (const Error& e) {  // e.g. a standing start: no SE(3) alignment of a point-like path
    notes_.push_back("no trajectory metrics: " + e.message());
  }
}

void TimingRecorder::observe(const Frame& f) {
  for (StageId s : stages_) ms_[std::size_t(s)].push_back(f.ms[std::size_t(s)]);
  total_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - f.t_in).count());
  if (f.network_ms) network_prepare_.push_back(f.network_ms->voxelize_and_maps), network_run_.push_back(f.network_ms->network);
  if (++frames_ % 1000 == 0) {  // bounded memory over long runs
    rss_every_1000_.push_back(eval::current_rss_mb());
    if (f.map_memory_mb) map_mb_every_1000_.push_back(*f.map_memory_mb);
  }
}

void TimingRecorder::finish(json& report) {
  json& t = report["timing_ms"];
  for (StageId s : stages_) t[stage_name(s)] = eval::stats_ms(ms_[std::size_t(s)]);
  t["total"] = eval::stats_ms(total_);
  if (!network_run_.empty()) {
    t["voxelize_and_maps"] = eval::stats_ms(network_prepare_);
    t["network"] = eval::stats_ms(network_run_);
  }
  report["peak_rss_mb"] = eval::peak_rss_mb();
  report["rss_mb_every_1000_frames"] = rss_every_1000_;
  if (!map_mb_every_1000_.empty() || !rss_every_1000_.empty()) report["map_mb_every_1000_frames"] = map_mb_every_1000_;
}

void ClassificationEvaluator::observe(const Frame& f) {
  const PointCloud& c = f.cloud;
  if (!c.has_label() || f.label4.size() != c.size()) return;  // no truth, or no network
  std::vector<std::uint8_t> truth(c.size(), learning::kIgnore);
  std::vector<float> target(c.size(), std::nanf(""));
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!std::isfinite(f.scores[i])) continue;  // outside the network's range gate
    truth[i] = learning::label4_from_sylva(c.label[i]);
    if (const auto t = traversability_target(c.label[i])) target[i] = *t;
  }
  metrics_.add_labels(truth, f.label4);
  metrics_.add_traversability(target, f.scores);
  used_ = true;
}

void ClassificationEvaluator::finish(json& report) {
  if (!used_) return;
  const auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json iou;
  for (int c = 0; c < 4; ++c) iou[learning::label4_name(c)] = num(metrics_.iou(c));
  report["classification"] = {{"miou", num(metrics_.miou())},
                              {"iou", iou},
                              {"traversability_accuracy", num(metrics_.traversability_accuracy())},
                              {"non_traversable_recall", num(metrics_.non_traversable_recall())},
                              {"ece", num(metrics_.ece())},
                              {"ece_binary", num(metrics_.ece_binary())}};
}

void VoxelEvaluator::observe(const Frame& f) {
  if (!f.cloud.has_label() || f.world.size() != f.cloud.size()) return;
  votes_.add(f.world, f.cloud.label, f.origin, map_.config().max_range);
  ++labelled_scans_;
}

GridEvaluator::GridEvaluator(std::unique_ptr<eval::GridTruth> truth, const SourceInfo& source, double min_range)
    : truth_(std::move(truth)), source_(source), min_range_(min_range) {
  if (!source_.truth.base_trajectory) throw Error("grid evaluation needs the simulator's trajectory", source.path);
}

void GridEvaluator::observe(const Frame& f) {
  if (!t_first_) t_first_ = f.t_start;
  t_last_ = f.t_end;
  if (!f.grid_window) throw Error("grid evaluation without grid window snapshots (GridStage::snapshot_layers)");
  truth_->record(*f.grid_window);
  if (!f.scan.has_label()) return;
  // Truth: the scan moved with the simulator's poses.
  const io::Trajectory& gt = *source_.truth.base_trajectory;
  const auto [ts, te] = scan_time_span(f.scan);
  const odometry::WorldScan w = odometry::world_scan(f.scan, source_.T_base_lidar, io::pose_at(gt, ts),
                                           io::pose_at(gt, te), min_range_);
  truth_->add_truth(w.points, w.labels, w.origin, *f.grid_window);
}

void GridEvaluator::finish(json& report) {
  result_ = truth_->finish(t_first_.value_or(0.0), t_last_);
  report["grid"].update(result_->report());
}

void FusionRecorder::observe(const Frame& f) {
  if (!f.fusion_stats || !f.fused) return;
  const fusion::FusionStats& s = *f.fusion_stats;
  sum_.input_points += s.input_points, sum_.in_fov += s.in_fov, sum_.occluded += s.occluded;
  sum_.low_confidence += s.low_confidence, sum_.projected_points += s.projected_points;
  sum_.agreement_points += s.agreement_points;
  if (s.label_agreement) agreement_ += *s.label_agreement * double(s.agreement_points);
  for (std::uint16_t l : f.fused->label)
    if (l && l < histogram_.size()) ++histogram_[l];
  ++frames_;
}

void FusionRecorder::finish(json& report) {
  json hist = json::object();
  for (std::size_t c = 1; c < histogram_.size(); ++c)
    if (histogram_[c]) hist[class_name(std::uint16_t(c))] = histogram_[c];
  report["fusion"] = {{"projected_points", sum_.projected_points}, {"input_points", sum_.input_points},
                      {"in_fov", sum_.in_fov},   {"occluded", sum_.occluded},
                      {"rejected", sum_.low_confidence}, {"class_histogram", hist}, {"frames", frames_}};
  if (sum_.agreement_points > 0) report["fusion"]["label_agreement"] = agreement_ / double(sum_.agreement_points);
}

}  // namespace sylva::pipeline
