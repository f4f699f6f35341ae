#include "sylva/pipeline/classification_stage.hpp"

#include <chrono>
#include <limits>

#include "sylva/core/classes.hpp"
#include "sylva/core/error.hpp"
#include "sylva/learning/labels.hpp"

namespace sylva::pipeline {

ClassificationStage::ClassificationStage(learning::Classifier network, const SourceInfo& source)
    : network_(std::move(network)), T_base_lidar_(source.T_base_lidar) {}

std::unique_ptr<ClassificationStage> ClassificationStage::from_labels(bool required) {
  std::unique_ptr<ClassificationStage> s(new ClassificationStage());
  s->labels_required_ = required;
  return s;
}

void ClassificationStage::process(Frame& f) {
  const auto t0 = std::chrono::steady_clock::now();
  points_ += f.cloud.size();
  if (network_) {
    learning::Classification r = network_->classify(f.cloud, T_base_lidar_);
    f.scores = std::move(r.score);
    f.label4 = std::move(r.label);
    f.network_ms = Frame::NetworkTiming{r.voxelize_ms + r.maps_ms, r.network_ms + r.scores_ms};
  } else if (f.cloud.has_label()) {
    f.scores.assign(f.cloud.size(), std::numeric_limits<float>::quiet_NaN());
    for (std::size_t i = 0; i < f.cloud.size(); ++i)
      if (const auto t = traversability_target(f.cloud.label[i])) f.scores[i] = *t;
  } else if (labels_required_) {
    throw Error("--scores labels needs per-point labels (a simulated sequence)");
  }
  f.ms[std::size_t(StageId::Classification)] =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace sylva::pipeline
