#include "sylva/io/sequence.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/ply.hpp"
#include "sylva/io/text.hpp"

namespace sylva::io {
namespace fs = std::filesystem;

PoseArray to_pose_array(const SE3& T) {
  const auto& q = T.so3().quaternion();
  const auto& t = T.translation();
  return {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
}

SE3 from_pose_array(const PoseArray& p) {
  return SE3(Eigen::Quaterniond(p[6], p[3], p[4], p[5]), Eigen::Vector3d(p[0], p[1], p[2]));
}

std::string sequence_scan_path(const std::string& dir, int index) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.ply", index);
  return (fs::path(dir) / "scans" / name).string();
}

std::string sequence_image_path(const std::string& dir, int index, bool label) {
  char name[40];
  std::snprintf(name, sizeof name, label ? "%06d_label.png" : "%06d.png", index);
  return (fs::path(dir) / "camera" / name).string();
}

bool is_sequence_dir(const std::string& dir) {
  std::error_code ec;
  return fs::is_regular_file(fs::path(dir) / "sequence.yaml", ec);
}

void write_sequence_meta(const std::string& dir, const SequenceMeta& meta) {
  write_file_atomic((fs::path(dir) / "sequence.yaml").string(),
                    "# sylva sequence, see docs/formats.md\n" + to_yaml(meta));
}

SequenceMeta read_sequence_meta(const std::string& dir) {
  const std::string path = (fs::path(dir) / "sequence.yaml").string();
  SequenceMeta meta = load_config<SequenceMeta>(path);
  if (meta.format != "sylva-sequence") throw Error("not a sylva sequence (format: " + meta.format + ")", path);
  if (meta.version != 1) throw Error("unsupported sequence version " + std::to_string(meta.version), path);
  if (meta.frames < 0) throw Error("negative frame count", path);
  return meta;
}

void write_sequence_scan(const std::string& dir, int index, const PointCloud& cloud) {
  write_ply(sequence_scan_path(dir, index), cloud, PlyFormat::BinaryLittleEndian, PlyTime::Nanoseconds);
}

CloudFile read_sequence_scan(const std::string& dir, int index) { return read_ply(sequence_scan_path(dir, index)); }

void write_imu_csv(const std::string& path, const std::vector<ImuSample>& samples) {
  std::string out = "t,ax,ay,az,gx,gy,gz\n";
  char buf[256];
  for (const auto& s : samples) {
    const int n = std::snprintf(buf, sizeof buf, "%.9f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", s.t, s.acc.x(), s.acc.y(),
                                s.acc.z(), s.gyro.x(), s.gyro.y(), s.gyro.z());
    out.append(buf, std::size_t(n));
  }
  write_file_atomic(path, out);
}

std::vector<ImuSample> read_imu_csv(const std::string& path, std::size_t* reordered) {
  const std::string text = read_file(path);
  const auto lines = split_lines(text);
  if (lines.empty() || lines[0].substr(0, 2) != "t,") throw Error("imu.csv must start with the header t,ax,...", path);
  std::vector<ImuSample> out;
  out.reserve(lines.size());
  double t_max = 0.0;
  for (std::size_t li = 1; li < lines.size(); ++li) {
    if (lines[li].empty()) continue;
    const std::string where = path + ":" + std::to_string(li + 1);
    std::vector<std::string_view> tok;
    std::size_t start = 0;
    const std::string_view line = lines[li];
    while (start <= line.size()) {
      const std::size_t comma = line.find(',', start);
      tok.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (tok.size() != 7) throw Error("IMU line has " + std::to_string(tok.size()) + " values, expected 7", where);
    ImuSample s;
    s.t = parse_double(tok[0], "t", where);
    for (int k = 0; k < 3; ++k) {
      s.acc[k] = parse_double(tok[1 + k], "acceleration", where);
      s.gyro[k] = parse_double(tok[4 + k], "angular rate", where);
    }
    if (!out.empty() && !(s.t > t_max)) {  // not after every sample before it
      if (!reordered) throw Error("IMU timestamps not increasing", where);
      ++*reordered;
    }
    t_max = out.empty() ? s.t : std::max(t_max, s.t);
    out.push_back(s);
  }
  if (reordered && *reordered) {  // a driver's late samples: back into time order, repeats dropped
    std::stable_sort(out.begin(), out.end(), [](const ImuSample& a, const ImuSample& b) { return a.t < b.t; });
    out.erase(std::unique(out.begin(), out.end(), [](const ImuSample& a, const ImuSample& b) { return a.t == b.t; }),
              out.end());
  }
  return out;
}

}  // namespace sylva::io
