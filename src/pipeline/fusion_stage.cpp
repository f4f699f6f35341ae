#include "sylva/pipeline/fusion_stage.hpp"

#include <algorithm>
#include <chrono>

#include "sylva/core/error.hpp"

namespace sylva::pipeline {
namespace {
using clock_type = std::chrono::steady_clock;
double ms_since(clock_type::time_point t) { return std::chrono::duration<double, std::milli>(clock_type::now() - t).count(); }
}  // namespace

FusionStage::FusionStage(const fusion::FusionConfig& config, const fusion::SegmentationConfig& segmentation,
                         const SourceInfo& source)
    : config_(config), segmenter_(fusion::make_segmenter(segmentation)), T_base_lidar_(source.T_base_lidar),
      cameras_(source.cameras) {
  if (cameras_.empty()) throw Error("camera fusion needs a recording with camera images", source.path);
}

void FusionStage::process(Frame& f) {
  f.camera_classes.assign(f.cloud.size(), 0);
  f.camera_confidence.assign(f.cloud.size(), 0.f);
  if (f.images.empty()) return;  // no image this sweep (or it could not be read): no classes
  const CameraImage& im = f.images.back();
  const auto t0 = clock_type::now();
  const fusion::Segmentation seg = segmenter_->segment(im.images);
  f.ms[std::size_t(StageId::Segmentation)] = ms_since(t0);
  const auto t1 = clock_type::now();
  // §IV-A: the points at the image time, by the frame's poses interpolated in se(3).
  PointCloud at_image = f.scan;
  if (f.posed) {
    const double span = f.t_end - f.t_start;
    const auto T_world_lidar = [&](double t) {
      return interpolate(f.T_start, f.T_end, span > 0 ? std::clamp((t - f.t_start) / span, 0.0, 1.0) : 1.0) * T_base_lidar_;
    };
    at_image = fusion::at_time(f.scan, T_world_lidar, im.stamp);
  }
  CameraInfo cam = cameras_.at(std::size_t(im.camera));
  if (cam.model.width == 0 && cam.model.height == 0) cam.model.width = im.images.rgb.width, cam.model.height = im.images.rgb.height;
  fusion::FusionStats stats;
  PointCloud fused = fusion::fuse(at_image, cam.T_camera_lidar, cam.model, seg, config_, &stats);
  const ExtraField* confidence = fused.extra("confidence");
  for (std::size_t i = 0; i < f.cloud.size(); ++i) {
    const std::size_t k = f.cloud_index.empty() ? i : f.cloud_index[i];
    f.camera_classes[i] = fused.label[k];
    f.camera_confidence[i] = confidence ? float(confidence->values[k]) : 1.f;
  }
  f.fused = std::move(fused);
  f.fusion_stats = stats;
  f.ms[std::size_t(StageId::Fusion)] = ms_since(t1);
}

}  // namespace sylva::pipeline
