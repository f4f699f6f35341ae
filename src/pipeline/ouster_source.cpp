// An Ouster pcap (the sensor's UDP lidar and IMU packets) with its metadata JSON. The base frame is
// the Ouster sensor frame: the decoder gives points there, and the IMU sits at imu_to_sensor.
#include "sources.hpp"
#include "sylva/core/error.hpp"
#include "sylva/ros/ouster.hpp"

namespace sylva::pipeline {

namespace {

class OusterSource : public FrameSource {
 public:
  OusterSource(const std::string& pcap, const SourceOptions& o) {
    const std::string meta_path = o.ouster_metadata.empty() ? ros::find_ouster_metadata(pcap) : o.ouster_metadata;
    const ros::OusterMetadata meta = ros::read_ouster_metadata(meta_path);
    ros::OusterRecording rec = ros::read_ouster_pcap(pcap, meta, o.ouster_sensor);
    if (rec.scans.empty()) throw Error(rec.notes.empty() ? "the capture holds no lidar scans" : rec.notes.back(), pcap);
    info_.path = pcap;
    info_.kind = "Ouster pcap";
    std::size_t partial = 0;
    for (auto& s : rec.scans) {
      partial += s.partial();
      scans_.push_back(std::move(s.cloud));
    }
    info_.frames = scans_.size();
    if (meta.fps > 0) info_.period = 1.0 / meta.fps;  // partial first/last scans skew the stamps' spacing
    else if (scans_.size() > 1) info_.period = (scans_.back().stamp - scans_.front().stamp) / double(scans_.size() - 1);
    Eigen::Matrix4d T = meta.imu_to_sensor;
    T.block<3, 1>(0, 3) *= 1e-3;  // mm
    info_.T_base_imu = SE3::from_matrix(T);
    info_.notes.push_back("Ouster metadata " + meta_path + " (" + meta.prod_line + ", " + meta.profile_name + ")");
    if (rec.bad_packets) info_.warnings.push_back(std::to_string(rec.bad_packets) + " damaged packets skipped");
    if (partial) info_.notes.push_back(std::to_string(partial) + " partial scans (first or last frame of the capture)");
    for (const std::string& n : rec.notes) info_.notes.push_back(n);
    imu_ = std::move(rec.imu);
  }

  PointCloud read_scan(std::size_t k) const override { return scans_[k]; }

 private:
  std::vector<PointCloud> scans_;
};

}  // namespace

std::unique_ptr<FrameSource> open_ouster_source(const std::string& pcap, const SourceOptions& options) {
  return std::make_unique<OusterSource>(pcap, options);
}

}  // namespace sylva::pipeline
