#pragma once
// Per-point traversability scores (D4.4 §3) for the cloud: the sparse-convolution network, or the
// simulator's classes as their training targets (ground 1.0, low vegetation 0.8, the rest 0.0).
#include <memory>
#include <optional>

#include "sylva/learning/classifier.hpp"
#include "sylva/pipeline/frame_source.hpp"
#include "sylva/pipeline/stage.hpp"

namespace sylva::pipeline {

class ClassificationStage : public Stage {
 public:
  // The network reads each cloud in the source's base frame (SourceInfo::T_base_lidar, issue 20).
  ClassificationStage(learning::Classifier network, const SourceInfo& source);
  // Scores from the cloud's labels; `required`: a cloud without labels is an error (else no scores).
  static std::unique_ptr<ClassificationStage> from_labels(bool required);

  StageId id() const override { return StageId::Classification; }
  void process(Frame& frame) override;
  std::size_t points() const { return points_; }  // processed so far
  const learning::Classifier* network() const { return network_ ? &*network_ : nullptr; }

 private:
  std::size_t points_ = 0;
  ClassificationStage() = default;
  std::optional<learning::Classifier> network_;
  SE3 T_base_lidar_;
  bool labels_required_ = false;
};

}  // namespace sylva::pipeline
