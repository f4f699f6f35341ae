// A sylva sequence directory (docs/formats.md): scans, imu.csv, camera images, the simulator's truth.
#include <filesystem>

#include "sources.hpp"
#include "sylva/core/error.hpp"
#include "sylva/fusion/sequence_input.hpp"
#include "sylva/io/image.hpp"
#include "sylva/io/sequence.hpp"

namespace sylva::pipeline {
namespace fs = std::filesystem;

namespace {

class SequenceSource : public FrameSource {
 public:
  explicit SequenceSource(const std::string& dir) : dir_(dir) {
    const io::SequenceMeta meta = io::read_sequence_meta(dir);
    info_.path = dir;
    info_.kind = "sylva sequence";
    info_.frames = std::size_t(std::max(meta.frames, 0));
    info_.period = meta.lidar.rate_hz > 0 ? 1.0 / meta.lidar.rate_hz : 0.1;
    info_.T_base_lidar = io::from_pose_array(meta.lidar.T_base_lidar);
    info_.T_base_imu = io::from_pose_array(meta.imu.T_base_imu);
    info_.lidar_min_range = meta.lidar.min_range;
    info_.robot_height = meta.robot_height_m;
    if (meta.camera.enabled) {
      info_.cameras.push_back({"camera", fusion::camera_model(meta.camera),
                               io::from_pose_array(meta.camera.T_base_camera).inverse() * info_.T_base_lidar});
      camera_times_ = fusion::read_camera_times(dir);
    }
    const fs::path imu = fs::path(dir) / "imu.csv";
    std::size_t reordered = 0;
    if (fs::exists(imu)) imu_ = io::read_imu_csv(imu.string(), &reordered);
    if (reordered)
      info_.warnings.push_back(std::to_string(reordered) + " IMU samples out of time order in " + imu.string() +
                               ": sorted back");
    read_truth(meta);
  }

  PointCloud read_scan(std::size_t k) const override { return io::read_sequence_scan(dir_, int(k)).cloud; }

  // One image per scan, taken at camera/times.csv's stamp (the simulator's camera runs with the LiDAR).
  std::vector<CameraImage> read_images(std::size_t k) const override {
    if (info_.cameras.empty() || k >= camera_times_.size()) return {};
    CameraImage im;
    im.stamp = camera_times_[k];
    im.images.rgb = io::read_png(io::sequence_image_path(dir_, int(k), false));
    im.images.label_image = io::read_png(io::sequence_image_path(dir_, int(k), true));
    return {std::move(im)};
  }

 private:
  void read_truth(const io::SequenceMeta& meta) {
    const fs::path gt = fs::path(dir_) / "gt";
    if (fs::exists(gt / "poses_imu.tum")) info_.truth.base_trajectory = io::read_tum((gt / "poses_imu.tum").string());
    if (fs::exists(gt / "poses_scan_end.tum")) info_.truth.scan_end_poses = (gt / "poses_scan_end.tum").string();
    if (fs::exists(gt)) info_.truth.grid_truth_dir = gt.string();
    info_.truth.sequence = meta;
  }

  std::string dir_;
  std::vector<double> camera_times_;
};

}  // namespace

std::unique_ptr<FrameSource> open_sequence_source(const std::string& dir) { return std::make_unique<SequenceSource>(dir); }

}  // namespace sylva::pipeline
