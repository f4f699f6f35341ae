#include "sylva/io/cloud_io.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "sylva/core/error.hpp"
#include "sylva/io/kitti.hpp"
#include "sylva/io/las.hpp"
#include "sylva/io/pcd.hpp"
#include "sylva/io/ply.hpp"
#include "sylva/io/text.hpp"

namespace sylva::io {
namespace fs = std::filesystem;

const char* to_string(FileKind k) {
  switch (k) {
    case FileKind::KittiBin: return "kitti-bin";
    case FileKind::SemanticKittiLabel: return "semantickitti-label";
    case FileKind::Ply: return "ply";
    case FileKind::Pcd: return "pcd";
    case FileKind::Las: return "las";
    case FileKind::KittiCalib: return "kitti-calib";
    case FileKind::KittiPoses: return "kitti-poses";
    case FileKind::KittiTimes: return "kitti-times";
    case FileKind::TumTrajectory: return "tum-trajectory";
    case FileKind::KittiSequence: return "kitti-sequence";
    case FileKind::SylvaSequence: return "sylva-sequence";
    case FileKind::Mcap: return "mcap";
    case FileKind::Rosbag2: return "rosbag2";
    case FileKind::Pcap: return "pcap";
    case FileKind::Unknown: return "unknown";
  }
  return "unknown";
}

namespace {

std::string head_of(const std::string& path, std::size_t n) {
  std::ifstream f(path, std::ios::binary);
  std::string s(n, '\0');
  f.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<std::size_t>(std::max<std::streamsize>(f.gcount(), 0)));
  return s;
}

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// Text files hold no magic: the first data line's shape says what they are.
FileKind detect_text(const std::string& path) {
  const std::string head = head_of(path, 4096);
  for (auto line : split_lines(head)) {
    const auto tok = split_whitespace(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    if (tok[0].back() == ':') return FileKind::KittiCalib;
    if (tok.size() == 12) return FileKind::KittiPoses;
    if (tok.size() == 8) return FileKind::TumTrajectory;
    if (tok.size() == 1) return FileKind::KittiTimes;
    return FileKind::Unknown;
  }
  return FileKind::Unknown;
}

}  // namespace

FileKind detect_kind(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error("no such file or directory", path);
  if (fs::is_directory(path, ec)) {
    if (fs::is_regular_file(fs::path(path) / "sequence.yaml", ec)) return FileKind::SylvaSequence;
    if (fs::is_regular_file(fs::path(path) / "metadata.yaml", ec)) return FileKind::Rosbag2;
    return fs::is_directory(fs::path(path) / "velodyne", ec) ? FileKind::KittiSequence : FileKind::Unknown;
  }
  const std::string head = head_of(path, 16);
  if (head.rfind("ply\n", 0) == 0 || head.rfind("ply\r\n", 0) == 0) return FileKind::Ply;
  if (head.rfind("LASF", 0) == 0) return FileKind::Las;
  if (head.rfind("\x89MCAP", 0) == 0) return FileKind::Mcap;
  if (head.rfind("SQLite format 3", 0) == 0) return FileKind::Rosbag2;
  // pcap: a1b2c3d4 (us) or a1b23c4d (ns) in either byte order.
  for (const char* m : {"\xd4\xc3\xb2\xa1", "\xa1\xb2\xc3\xd4", "\x4d\x3c\xb2\xa1", "\xa1\xb2\x3c\x4d"})
    if (head.rfind(m, 0) == 0 && head.size() >= 4) return FileKind::Pcap;
  const std::string ext = lower_extension(path);
  if (ext == ".pcd" || head.rfind("# .PCD", 0) == 0 || head.rfind("VERSION", 0) == 0) return FileKind::Pcd;
  if (ext == ".bin") return FileKind::KittiBin;
  if (ext == ".label") return FileKind::SemanticKittiLabel;
  if (ext == ".ply") return FileKind::Ply;  // without magic: read_ply reports the bad magic
  if (ext == ".las") return FileKind::Las;
  if (ext == ".mcap") return FileKind::Mcap;  // without magic: the MCAP reader reports it
  if (ext == ".db3") return FileKind::Rosbag2;
  if (ext == ".pcap") return FileKind::Pcap;
  if (ext == ".txt" || ext == ".tum" || ext == ".kitti" || ext.empty()) return detect_text(path);
  return FileKind::Unknown;
}

CloudFile read_cloud(const std::string& path) {
  switch (const FileKind k = detect_kind(path)) {
    case FileKind::KittiBin: return read_kitti_bin(path);
    case FileKind::Ply: return read_ply(path);
    case FileKind::Pcd: return read_pcd(path);
    case FileKind::Las: return read_las(path);
    case FileKind::Unknown: throw Error("unknown file format (expected .ply, .pcd, .las or KITTI .bin)", path);
    default: throw Error(std::string("not a point cloud file but a ") + to_string(k), path);
  }
}

void write_cloud(const std::string& path, const PointCloud& cloud) {
  const std::string ext = lower_extension(path);
  if (ext == ".ply") return write_ply(path, cloud);
  if (ext == ".pcd") return write_pcd(path, cloud);
  if (ext == ".bin") return write_kitti_bin(path, cloud);
  throw Error("cannot write format '" + ext + "' (use .ply, .pcd or .bin)", path);
}

}  // namespace sylva::io
