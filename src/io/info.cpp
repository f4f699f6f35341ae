#include "sylva/io/info.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "sylva/core/classes.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/kitti.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"

namespace sylva::io {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

template <class T>
json histogram(const std::vector<T>& values) {
  std::map<long long, std::size_t> h;
  for (const auto v : values) ++h[static_cast<long long>(v)];
  json out = json::object();
  for (const auto& [k, n] : h) out[std::to_string(k)] = n;
  return out;
}

std::string default_label_path(const std::string& bin) {
  const fs::path p(bin);
  if (p.parent_path().filename() != "velodyne") return {};
  const fs::path label = p.parent_path().parent_path() / "labels" / (p.stem().string() + ".label");
  std::error_code ec;
  return fs::exists(label, ec) ? label.string() : std::string();
}

json describe_cloud(const std::string& path, FileKind kind, const InfoOptions& opt) {
  CloudFile f;
  std::string labels;
  if (kind == FileKind::KittiBin) {
    labels = opt.labels.empty() ? default_label_path(path) : opt.labels;
    f = read_semantic_kitti(path, labels);
  } else {
    if (!opt.labels.empty()) throw Error("--labels applies to KITTI .bin scans only", opt.labels);
    f = read_cloud(path);
  }
  const PointCloud& c = f.cloud;
  json j;
  j["format"] = f.format;
  j["points"] = c.size();
  j["fields"] = c.field_names();
  std::size_t non_finite = 0, at_origin = 0;
  for (const auto& p : c.xyz) {
    non_finite += p.allFinite() ? 0 : 1;
    at_origin += (p.x() == 0.0 && p.y() == 0.0 && p.z() == 0.0) ? 1 : 0;
  }
  j["non_finite_points"] = non_finite;
  // Sensors write no-return points as zeros (RELLIS-3D, organised Ouster clouds).
  j["zero_points"] = at_origin;
  if (const auto b = bounds(c)) j["bounds"] = {{"min", vec3(b->min)}, {"max", vec3(b->max)}};
  if (c.has_time()) {
    const auto [lo, hi] = std::minmax_element(c.time.begin(), c.time.end());
    j["time"] = {{"stamp", c.stamp}, {"min_s", *lo}, {"max_s", *hi}};
  }
  if (c.has_label()) {
    j["class_field"] = "label";
    j["class_histogram"] = histogram(c.label);
  } else if (const ExtraField* cls = c.extra("classification")) {
    j["class_field"] = "classification";
    j["class_histogram"] = histogram(cls->values);
  }
  if (!labels.empty()) j["labels"] = labels;
  json header = json::array();
  for (const auto& [k, v] : f.header) header.push_back({k, v});
  j["header"] = header;
  return j;
}

json describe_trajectory(const Trajectory& t) {
  json j;
  j["poses"] = t.size();
  j["duration_s"] = t.stamps.back() - t.stamps.front();
  j["path_length_m"] = path_length(t);
  j["start"] = vec3(t.poses.front().translation());
  j["end"] = vec3(t.poses.back().translation());
  return j;
}

std::size_t count_files(const fs::path& dir, const std::string& ext) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ext) ++n;
  return n;
}

json describe_sylva_sequence(const std::string& path) {
  const fs::path dir(path);
  const SequenceMeta meta = read_sequence_meta(path);
  json j;
  j["format"] = "sylva sequence v" + std::to_string(meta.version);
  j["preset"] = meta.preset;
  j["seed"] = meta.seed;
  j["lidar"] = {{"model", meta.lidar.model}, {"rate_hz", meta.lidar.rate_hz}, {"rings", meta.lidar.rings}};
  // Counts come from the files, not from the metadata, so a damaged sequence shows.
  const std::size_t scans = count_files(dir / "scans", ".ply");
  j["scans"] = scans;
  if (scans != std::size_t(meta.frames))
    throw Error("sequence.yaml says " + std::to_string(meta.frames) + " frames but scans/ holds " +
                    std::to_string(scans),
                path);
  std::map<long long, std::size_t> classes;
  std::size_t points = 0;
  double t_first = 0.0, t_last = 0.0;
  for (int k = 0; k < meta.frames; ++k) {
    const PointCloud c = read_sequence_scan(path, k).cloud;
    points += c.size();
    for (auto l : c.label) ++classes[l];
    if (k == 0) t_first = c.stamp;
    t_last = c.stamp + 1.0 / meta.lidar.rate_hz;
  }
  j["points"] = points;
  j["duration_s"] = t_last - t_first;
  j["class_field"] = "label";
  json hist = json::object();
  for (const auto& [k, n] : classes) hist[std::to_string(k)] = n;
  j["class_histogram"] = hist;
  const std::vector<ImuSample> imu = read_imu_csv((dir / "imu.csv").string());
  j["imu"] = {{"samples", imu.size()},
              {"rate_hz_declared", meta.imu.rate_hz},
              {"rate_hz_measured", imu.size() > 1 ? double(imu.size() - 1) / (imu.back().t - imu.front().t) : 0.0}};
  std::size_t images = 0, label_images = 0;
  std::error_code ec;
  if (fs::is_directory(dir / "camera", ec))
    for (const auto& e : fs::directory_iterator(dir / "camera", ec))
      if (e.path().extension() == ".png")
        (e.path().stem().string().ends_with("_label") ? label_images : images) += 1;
  j["camera"] = {{"enabled", meta.camera.enabled}, {"images", images}, {"label_images", label_images}};
  j["ground_truth"] = json::object();
  for (const char* f : {"gt/poses_imu.tum", "gt/poses_scan_end.tum", "gt/footprint.csv", "gt/elevation.npy",
                        "gt/traversable.npy"})
    j["ground_truth"][f] = fs::exists(dir / f, ec);
  if (fs::exists(dir / "gt/poses_scan_end.tum", ec))
    j["trajectory"] = describe_trajectory(read_tum((dir / "gt/poses_scan_end.tum").string()));
  return j;
}

}  // namespace

json describe(const std::string& path, const InfoOptions& opt) {
  const FileKind kind = detect_kind(path);
  json j;
  switch (kind) {
    case FileKind::KittiBin:
    case FileKind::Ply:
    case FileKind::Pcd:
    case FileKind::Las: j = describe_cloud(path, kind, opt); break;
    case FileKind::SemanticKittiLabel: {
      const SemanticLabels l = read_semantic_kitti_labels(path);
      j["format"] = "SemanticKITTI label";
      j["points"] = l.label.size();
      j["class_field"] = "label";
      j["class_histogram"] = histogram(l.label);
      break;
    }
    case FileKind::KittiCalib: {
      const KittiCalib c = read_kitti_calib(path);
      j["format"] = "KITTI calib";
      j["matrices"] = json::array();
      for (const auto& [name, m] : c.matrices) j["matrices"].push_back(name);
      if (c.has_tr()) {
        const Eigen::Matrix4d T = c.tr().matrix();
        j["tr_velodyne_to_camera"] = json::array();
        for (int r = 0; r < 4; ++r) j["tr_velodyne_to_camera"].push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
      }
      break;
    }
    case FileKind::KittiPoses:
      j = describe_trajectory(read_kitti_poses(path));
      j["format"] = "KITTI poses";
      break;
    case FileKind::TumTrajectory:
      j = describe_trajectory(read_tum(path));
      j["format"] = "TUM trajectory";
      break;
    case FileKind::KittiTimes: throw Error("a KITTI times file holds no data of its own; run info on the sequence", path);
    case FileKind::KittiSequence: {
      const fs::path dir(path);
      j["format"] = "KITTI sequence";
      j["scans"] = count_files(dir / "velodyne", ".bin");
      j["label_files"] = count_files(dir / "labels", ".label");
      std::error_code ec;
      if (fs::exists(dir / "calib.txt", ec)) {
        j["calib"] = json::array();
        for (const auto& [name, m] : read_kitti_calib((dir / "calib.txt").string()).matrices) j["calib"].push_back(name);
      }
      if (fs::exists(dir / "poses.txt", ec)) {
        const std::string times = fs::exists(dir / "times.txt", ec) ? (dir / "times.txt").string() : "";
        j["trajectory"] = describe_trajectory(read_kitti_poses((dir / "poses.txt").string(), times));
      }
      break;
    }
    case FileKind::SylvaSequence: j = describe_sylva_sequence(path); break;
    case FileKind::Mcap:
    case FileKind::Rosbag2:
    case FileKind::Pcap:  // recordings are described by sylva_ros (ros/recording_info.hpp)
      throw Error(std::string("io::describe does not read ") + to_string(kind) + "; use ros::describe_recording", path);
    case FileKind::Unknown:
      throw Error(fs::is_directory(path) ? "directory is not a sequence sylva reads (no velodyne/)"
                                         : "unknown file format",
                  path);
  }
  j["path"] = path;
  j["kind"] = to_string(kind);
  return j;
}

std::string format_info_text(const json& j) {
  std::ostringstream os;
  auto num = [](const json& v) {
    std::ostringstream s;
    s.precision(10);
    s << v.get<double>();
    return s.str();
  };
  os << j.value("path", "") << ": " << j.value("format", "") << "\n";
  for (const char* key : {"preset", "points", "scans", "label_files", "poses", "non_finite_points", "zero_points"})
    if (j.contains(key)) os << "  " << key << ": " << j[key].dump() << "\n";
  if (j.contains("fields")) {
    os << "  fields:";
    for (const auto& f : j["fields"]) os << " " << f.get<std::string>();
    os << "\n";
  }
  if (j.contains("bounds")) {
    const auto& b = j["bounds"];
    os << "  bounds: [" << num(b["min"][0]) << ", " << num(b["min"][1]) << ", " << num(b["min"][2]) << "] .. ["
       << num(b["max"][0]) << ", " << num(b["max"][1]) << ", " << num(b["max"][2]) << "]\n";
  }
  if (j.contains("time"))
    os << "  time: stamp " << num(j["time"]["stamp"]) << " s, " << num(j["time"]["min_s"]) << " .. "
       << num(j["time"]["max_s"]) << " s\n";
  if (j.contains("imu"))
    os << "  imu: " << j["imu"]["samples"].dump() << " samples at " << num(j["imu"]["rate_hz_measured"]) << " Hz\n";
  if (j.contains("camera") && j["camera"].is_object())
    os << "  camera: " << j["camera"]["images"].dump() << " images, " << j["camera"]["label_images"].dump()
       << " label images\n";
  if (j.contains("duration_s")) os << "  duration: " << num(j["duration_s"]) << " s\n";
  if (j.contains("path_length_m")) os << "  path length: " << num(j["path_length_m"]) << " m\n";
  if (j.contains("labels")) os << "  labels: " << j["labels"].get<std::string>() << "\n";
  if (j.contains("class_histogram")) {
    os << "  classes (" << j.value("class_field", "") << "):";
    std::vector<std::pair<long long, std::string>> classes;  // JSON keys sort as text; print by id
    for (const auto& [k, v] : j["class_histogram"].items()) classes.push_back({std::stoll(k), v.dump()});
    std::sort(classes.begin(), classes.end());
    // sylva sequences store sylva class ids: name them.
    const bool sylva_ids = j.value("kind", "") == "sylva-sequence";
    for (const auto& [k, v] : classes) {
      os << " " << k;
      if (sylva_ids) os << "(" << class_name(static_cast<std::uint16_t>(k)) << ")";
      os << ":" << v;
    }
    os << "\n";
  }
  for (const char* key : {"matrices", "calib"})
    if (j.contains(key)) {
      os << "  " << key << ":";
      for (const auto& m : j[key]) os << " " << m.get<std::string>();
      os << "\n";
    }
  if (j.contains("trajectory"))
    os << "  trajectory: " << j["trajectory"]["poses"].dump() << " poses, "
       << num(j["trajectory"]["path_length_m"]) << " m\n";
  if (j.contains("header") && !j["header"].empty()) {
    os << "  header:\n";
    for (const auto& kv : j["header"]) os << "    " << kv[0].get<std::string>() << ": " << kv[1].get<std::string>() << "\n";
  }
  return os.str();
}

}  // namespace sylva::io
