#pragma once
// Camera fusion (Overcoming Nature §IV-A): each frame's image segmented, the scan moved to the image
// time with the frame's poses, projected, and every cloud point given the class and confidence of
// the pixel it falls on (Frame::camera_classes, camera_confidence; 0 where no camera sees it).
#include <memory>

#include "sylva/fusion/fusion.hpp"
#include "sylva/fusion/segmentation.hpp"
#include "sylva/pipeline/frame_source.hpp"
#include "sylva/pipeline/stage.hpp"

namespace sylva::pipeline {

class FusionStage : public Stage {
 public:
  // Throws sylva::Error when the source has no camera or the back end cannot start.
  FusionStage(const fusion::FusionConfig& config, const fusion::SegmentationConfig& segmentation,
              const SourceInfo& source);
  StageId id() const override { return StageId::Fusion; }
  void process(Frame& frame) override;

 private:
  fusion::FusionConfig config_;
  std::unique_ptr<fusion::Segmenter> segmenter_;
  SE3 T_base_lidar_;
  std::vector<CameraInfo> cameras_;
};

}  // namespace sylva::pipeline
