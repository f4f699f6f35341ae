#include "sylva/fusion/sequence_input.hpp"

#include <filesystem>
#include <sstream>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/image.hpp"

namespace sylva::fusion {

CameraModel camera_model(const io::CameraMeta& m) {
  CameraModel c;
  c.width = m.width, c.height = m.height, c.fx = m.fx, c.fy = m.fy, c.cx = m.cx, c.cy = m.cy;
  return c;  // the simulator's camera has no distortion
}

std::vector<double> read_camera_times(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / "camera" / "times.csv").string();
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);  // index,t
  std::vector<double> t;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const auto comma = line.find(',');
    try {
      if (comma == std::string::npos || std::stoi(line.substr(0, comma)) != int(t.size())) throw Error("");
      t.push_back(std::stod(line.substr(comma + 1)));
    } catch (const std::exception&) {
      throw Error("bad line in camera times (want 'index,t' with consecutive indices)", path + ":" + std::to_string(n));
    }
  }
  return t;
}

SequenceFrame load_sequence_frame(const std::string& dir, const io::SequenceMeta& meta, int index,
                                  const std::vector<double>& camera_times,
                                  const std::function<SE3(double)>& T_world_base) {
  if (!meta.camera.enabled) throw Error("the sequence has no camera images (simulate with --camera)", dir);
  if (index < 0 || std::size_t(index) >= camera_times.size())
    throw Error("no camera image " + std::to_string(index) + " in camera/times.csv", dir);
  SequenceFrame f;
  f.t_image = camera_times[std::size_t(index)];
  f.camera = camera_model(meta.camera);
  const SE3 T_base_lidar = io::from_pose_array(meta.lidar.T_base_lidar);
  f.T_camera_lidar = io::from_pose_array(meta.camera.T_base_camera).inverse() * T_base_lidar;
  f.scan = io::read_sequence_scan(dir, index).cloud;
  if (T_world_base) f.scan = at_time(f.scan, [&](double t) { return T_world_base(t) * T_base_lidar; }, f.t_image);
  f.images.rgb = io::read_png(io::sequence_image_path(dir, index, false));
  f.images.label_image = io::read_png(io::sequence_image_path(dir, index, true));
  return f;
}

}  // namespace sylva::fusion
