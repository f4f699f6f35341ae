// A KITTI / SemanticKITTI sequence directory: velodyne/*.bin, times.txt, labels/*.label. No IMU, no
// per-point time (the dataset's scans are already deskewed); labels mapped to sylva classes with
// data/classes/semantickitti.yaml.
#include <algorithm>
#include <filesystem>

#include "sources.hpp"
#include "sylva/core/class_map.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/kitti.hpp"

namespace sylva::pipeline {
namespace fs = std::filesystem;

namespace {

class KittiSource : public FrameSource {
 public:
  explicit KittiSource(const std::string& dir) {
    for (const auto& e : fs::directory_iterator(fs::path(dir) / "velodyne"))
      if (e.path().extension() == ".bin") scans_.push_back(e.path().string());
    std::sort(scans_.begin(), scans_.end());
    const fs::path times = fs::path(dir) / "times.txt";
    if (fs::exists(times)) stamps_ = io::read_kitti_times(times.string());
    info_.path = dir;
    info_.kind = "KITTI sequence";
    info_.frames = scans_.size();
    labels_dir_ = fs::path(dir) / "labels";
  }

  PointCloud read_scan(std::size_t k) const override {
    const fs::path label = labels_dir_ / (fs::path(scans_[k]).stem().string() + ".label");
    PointCloud c = io::read_semantic_kitti(scans_[k], fs::exists(label) ? label.string() : "").cloud;
    if (c.has_label()) {
      const ClassMap& to_sylva = builtin_class_map("semantickitti");
      for (std::uint16_t& l : c.label) l = to_sylva(l);
    }
    c.stamp = k < stamps_.size() ? stamps_[k] : double(k) * info_.period;
    return c;
  }

 private:
  std::vector<std::string> scans_;
  std::vector<double> stamps_;
  fs::path labels_dir_;
};

}  // namespace

std::unique_ptr<FrameSource> open_kitti_source(const std::string& dir) { return std::make_unique<KittiSource>(dir); }

}  // namespace sylva::pipeline
