#include "ouster_scans.hpp"

#include <algorithm>
#include <cmath>

namespace sylva::ros::ouster {

BeamGeometry::BeamGeometry(const OusterMetadata& m)
    : offset_x_mm_(m.beam_offset_x_mm),
      offset_z_mm_(m.beam_offset_z_mm),
      offset_mm_(std::hypot(m.beam_offset_x_mm, m.beam_offset_z_mm)),
      R_(m.lidar_to_sensor.block<3, 3>(0, 0)),
      t_mm_(m.lidar_to_sensor.block<3, 1>(0, 3)) {
  for (std::size_t i = 0; i < m.beam_altitude_deg.size(); ++i) {
    const double alt = m.beam_altitude_deg[i] * M_PI / 180.0, azi = -m.beam_azimuth_deg[i] * M_PI / 180.0;
    cos_alt_.push_back(std::cos(alt));
    sin_alt_.push_back(std::sin(alt));
    cos_azi_.push_back(std::cos(azi));
    sin_azi_.push_back(std::sin(azi));
  }
  for (int c = 0; c < m.columns_per_frame; ++c) {
    const double enc = 2.0 * M_PI * (1.0 - double(c) / m.columns_per_frame);
    cos_enc_.push_back(std::cos(enc));
    sin_enc_.push_back(std::sin(enc));
  }
}

Eigen::Vector3d BeamGeometry::point(int beam, int measurement_id, double range_mm) const {
  const std::size_t i = std::size_t(beam), c = std::size_t(measurement_id);
  const double ce = cos_enc_[c], se = sin_enc_[c];
  const double ca = ce * cos_azi_[i] - se * sin_azi_[i], sa = se * cos_azi_[i] + ce * sin_azi_[i];  // encoder + azimuth
  const double r = range_mm - offset_mm_;
  const Eigen::Vector3d lidar_mm(r * ca * cos_alt_[i] + offset_x_mm_ * ce, r * sa * cos_alt_[i] + offset_x_mm_ * se,
                                 r * sin_alt_[i] + offset_z_mm_);
  return (R_ * lidar_mm + t_mm_) * 1e-3;
}

ScanAssembler::Open& ScanAssembler::scan_for(const PacketHeader& h) {
  for (Open& o : open_)
    if (o.scan.frame_id == h.frame_id && o.init_id == h.init_id) return o;
  if (open_.size() == 2) {
    close(open_.front());
    open_.pop_front();
  }
  Open& o = open_.emplace_back();
  o.scan.frame_id = h.frame_id;
  o.scan.window_columns = m_.window_columns();
  o.init_id = h.init_id;
  o.seen.assign(std::size_t(m_.columns_per_frame), false);
  return o;
}

void ScanAssembler::add(std::string_view packet, const PacketHeader& h) {
  Open& o = scan_for(h);
  for (int c = 0; c < L_.columns; ++c) {
    const char* col = packet.data() + L_.column(c);
    const ColumnHeader ch = read_column(L_, col);
    if (!ch.valid || ch.measurement_id >= m_.columns_per_frame) continue;
    if (o.seen[std::size_t(ch.measurement_id)]) {
      ++duplicates_;
      continue;
    }
    o.seen[std::size_t(ch.measurement_id)] = true;
    add_column(o, col, ch);
  }
}

void ScanAssembler::add_column(Open& o, const char* column, const ColumnHeader& c) {
  ++o.scan.columns;
  o.scan.pixels += std::size_t(L_.pixels);
  o.t0 = std::min(o.t0, c.timestamp);
  for (int i = 0; i < L_.pixels; ++i) {
    const char* px = column + L_.column_header + std::size_t(i) * L_.pixel;
    add_point(o.scan.cloud, o.ns, i, c, px, profile_.range, profile_.reflectivity);
    if (profile_.range2.present()) add_point(o.second, o.second_ns, i, c, px, profile_.range2, profile_.reflectivity2);
  }
}

void ScanAssembler::add_point(PointCloud& cloud, std::vector<std::uint64_t>& ns, int beam, const ColumnHeader& c,
                              const char* px, Bits range, Bits reflectivity) const {
  const std::uint64_t range_mm = get_bits(px, range);
  if (range_mm == 0) return;  // no return
  cloud.xyz.push_back(geometry_.point(beam, c.measurement_id, double(range_mm)));
  cloud.intensity.push_back(float(get_bits(px, reflectivity)));
  cloud.ring.push_back(std::uint16_t(beam));
  ns.push_back(c.timestamp);
}

void ScanAssembler::close(Open& o) {
  PointCloud& cloud = o.scan.cloud;
  o.scan.second_returns = o.second.size();
  if (profile_.range2.present()) {  // the second returns follow the first, "return" tells them apart
    ExtraField& ret = cloud.add_extra("return");
    std::fill(ret.values.begin(), ret.values.end(), 1.0);
    cloud.xyz.insert(cloud.xyz.end(), o.second.xyz.begin(), o.second.xyz.end());
    cloud.intensity.insert(cloud.intensity.end(), o.second.intensity.begin(), o.second.intensity.end());
    cloud.ring.insert(cloud.ring.end(), o.second.ring.begin(), o.second.ring.end());
    o.ns.insert(o.ns.end(), o.second_ns.begin(), o.second_ns.end());
    ret.values.resize(cloud.size(), 2.0);
  }
  cloud.stamp = double(o.t0) * 1e-9;
  cloud.time.resize(o.ns.size());
  for (std::size_t k = 0; k < o.ns.size(); ++k) cloud.time[k] = float(double(o.ns[k] - o.t0) * 1e-9);
  done_.push_back(std::move(o.scan));
}

std::vector<OusterScan> ScanAssembler::finish() {
  for (Open& o : open_) close(o);
  open_.clear();
  std::erase_if(done_, [](const OusterScan& s) { return s.columns == 0; });  // frames of invalid columns only
  return std::move(done_);
}

}  // namespace sylva::ros::ouster
