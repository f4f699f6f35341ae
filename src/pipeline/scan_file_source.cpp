// One scan file (PLY, PCD, LAS, KITTI .bin) as a one-frame source, with an optional camera image and
// its calibration for `sylva fuse` (SourceOptions::camera).
#include <array>
#include <sstream>

#include "sources.hpp"
#include "sylva/core/error.hpp"
#include "sylva/fusion/calibration.hpp"
#include "sylva/io/cloud_io.hpp"

namespace sylva::pipeline {

namespace {

std::array<double, 5> parse_distortion(const std::string& s) {
  std::array<double, 5> d = {0, 0, 0, 0, 0};
  std::istringstream in(s);
  std::string tok;
  std::size_t n = 0;
  while (std::getline(in, tok, ',')) {
    if (n == 5) throw Error("--distortion takes at most 5 values k1,k2,p1,p2,k3", s);
    try {
      d[n++] = std::stod(tok);
    } catch (const std::exception&) {
      throw Error("--distortion must be numbers k1,k2,p1,p2,k3", s);
    }
  }
  return d;
}

class ScanFileSource : public FrameSource {
 public:
  // The scan and its image are read here: a one-frame source has no later frame to skip to, so a
  // file that cannot be read is the command's error.
  ScanFileSource(const std::string& path, const SourceOptions& o) : scan_(io::read_cloud(path).cloud), camera_(o.camera) {
    info_.path = path;
    info_.kind = "scan file";
    info_.frames = 1;
    if (o.T_base_lidar) info_.T_base_lidar = *o.T_base_lidar;
    if (camera_.image.empty()) {
      if (!camera_.intrinsics.empty() || !camera_.extrinsic.empty() || !camera_.labels.empty())
        throw Error("a camera calibration or class image needs --image");
      return;
    }
    if (camera_.intrinsics.empty() || camera_.extrinsic.empty())
      throw Error("a camera image on a single scan needs --intrinsics and --extrinsic");
    CameraInfo cam;
    cam.name = "camera";
    cam.model = fusion::read_intrinsics(camera_.intrinsics);
    if (!camera_.distortion.empty()) cam.model.distortion = parse_distortion(camera_.distortion);
    cam.T_camera_lidar = fusion::read_transform(camera_.extrinsic);
    if (camera_.invert_extrinsic) cam.T_camera_lidar = cam.T_camera_lidar.inverse();
    info_.cameras.push_back(cam);
    images_ = load_images();
  }

  PointCloud read_scan(std::size_t) const override { return scan_; }

  std::vector<CameraImage> read_images(std::size_t) const override { return images_; }

 private:
  std::vector<CameraImage> load_images() const {
    CameraImage im;
    im.images.rgb = fusion::read_image(camera_.image);
    if (!camera_.labels.empty())
      (camera_.labels_are_sylva ? im.images.label_image : im.images.class_image) = fusion::read_image(camera_.labels, true);
    if (!camera_.confidence.empty()) im.images.confidence_image = fusion::read_image(camera_.confidence, true);
    return {std::move(im)};
  }

  PointCloud scan_;
  SourceOptions::Camera camera_;
  std::vector<CameraImage> images_;
};

}  // namespace

std::unique_ptr<FrameSource> open_scan_file_source(const std::string& path, const SourceOptions& options) {
  return std::make_unique<ScanFileSource>(path, options);
}

}  // namespace sylva::pipeline
