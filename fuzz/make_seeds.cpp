// Writes the fuzzers' seed corpora: small valid files cut from the real recordings of
// ../shared/data (first points / records, headers patched to match) and sylva's own
// encodings of every message type. Usage: make_seeds DATA_DIR OUT_DIR
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <string>

#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/core/imu_sample.hpp"
#include "sylva/grid/config.hpp"
#include "sylva/io/byte_reader.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/pcd.hpp"
#include "sylva/io/ply.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/text.hpp"
#include "sylva/map/config.hpp"
#include "sylva/odometry/config.hpp"
#include "sylva/ros/mcap.hpp"
#include "sylva/ros/messages.hpp"
#include "sylva/ros/pointcloud2.hpp"

namespace fs = std::filesystem;
using namespace sylva;

namespace {

fs::path g_out;
std::string g_data;

void seed(const std::string& target, const std::string& name, std::string_view bytes) {
  fs::create_directories(g_out / target);
  write_file_atomic((g_out / target / name).string(), bytes);
}
bool have(const std::string& rel) { return fs::exists(g_data + "/" + rel); }
std::string real(const std::string& rel) { return read_file(g_data + "/" + rel); }
std::string head_lines(const std::string& text, std::size_t n) {
  std::size_t pos = 0;
  for (std::size_t i = 0; i < n && pos != std::string::npos; ++i) pos = text.find('\n', pos + 1);
  return pos == std::string::npos ? text : text.substr(0, pos + 1);
}

PointCloud first_points(const PointCloud& c, std::size_t n) {
  std::vector<std::size_t> idx(std::min(n, c.size()));
  std::iota(idx.begin(), idx.end(), 0);
  return select(c, idx);
}

// LAS: keep the header, VLRs and the first n records; point counts patched (1.0-1.4 fields).
std::string cut_las(const std::string& las, std::uint32_t n) {
  const io::ByteReader r(las, "las");
  const auto offset = r.read<std::uint32_t>(96);
  const auto record = r.read<std::uint16_t>(105);
  std::string out = las.substr(0, std::min<std::size_t>(las.size(), offset + std::size_t(n) * record));
  if (r.read<std::uint32_t>(107) != 0) std::memcpy(out.data() + 107, &n, 4);  // 0 for 1.4 formats 6-10
  if (r.read<std::uint8_t>(25) >= 4 && out.size() >= 255) {
    const std::uint64_t n64 = n, none = 0;
    const std::uint32_t no_evlrs = 0;  // nothing after the cut
    std::memcpy(out.data() + 247, &n64, 8);
    std::memcpy(out.data() + 235, &none, 8);
    std::memcpy(out.data() + 243, &no_evlrs, 4);
  }
  return out;
}

// pcap: the global header and the first records up to `budget` bytes, plus every small
// record (IMU packets) of the capture.
std::string cut_pcap(const std::string& cap, std::size_t budget) {
  const io::ByteReader r(cap, "pcap");
  std::string out = cap.substr(0, 24);
  for (std::size_t pos = 24; pos + 16 <= cap.size();) {
    const std::size_t incl = r.read<std::uint32_t>(pos + 8);
    if (pos + 16 + incl > cap.size()) break;
    if (out.size() < budget || incl < 200) out.append(cap, pos, 16 + incl);
    pos += 16 + incl;
  }
  return out;
}

ros::PointCloud2 small_cloud2() {
  PointCloud c;
  for (int i = 0; i < 4; ++i) {
    c.xyz.emplace_back(i, 2.0 * i, -1.0);
    c.intensity.push_back(10.0f * i);
    c.time.push_back(0.01f * i);
    c.ring.push_back(i);
  }
  c.stamp = 12.5;
  return ros::to_point_cloud2(c, "lidar");
}

void message_seeds() {
  auto cdr = [](char type, const std::string& name, const std::string& body) { seed("cdr", name, std::string(1, type) + body); };
  cdr(0, "pointcloud2", ros::encode(small_cloud2()));
  ros::PointCloud2Options opt;
  opt.time = ros::TimeField::FloatSeconds;
  PointCloud c = ros::to_point_cloud(small_cloud2(), "seed");
  cdr(0, "pointcloud2_float_time", ros::encode(ros::to_point_cloud2(c, "lidar", opt)));
  ros::Imu imu;
  imu.header.frame_id = "imu";
  imu.linear_acceleration.z = 9.81;
  cdr(1, "imu", ros::encode(imu));
  ros::Image img;
  img.width = 2, img.height = 2, img.encoding = "rgb8", img.step = 6, img.data.assign(12, '\x7f');
  cdr(2, "image", ros::encode(img));
  ros::CompressedImage ci;
  ci.format = "png";
  ci.data = "\x89PNG";
  cdr(3, "compressed_image", ros::encode(ci));
  cdr(4, "camera_info", ros::encode(ros::CameraInfo{}));
  ros::TFMessage tf;
  tf.transforms.resize(2);
  tf.transforms[0].child_frame_id = "base", tf.transforms[1].child_frame_id = "lidar";
  cdr(5, "tf", ros::encode(tf));
  cdr(6, "odometry", ros::encode(ros::Odometry{}));
  ros::Path path;
  path.poses.resize(3);
  cdr(7, "path", ros::encode(path));
  ros::GridMap g;
  g.layers = {"elevation"};
  g.data.resize(1);
  g.data[0].dim.resize(2);
  g.data[0].data.assign(4, 1.0f);
  cdr(8, "gridmap", ros::encode(g));

  // Small bags of the same messages: each compression, several chunks, with a summary.
  for (const auto& [name, comp] : {std::pair{"none", ros::McapCompression::None}, std::pair{"zstd", ros::McapCompression::Zstd},
                                   std::pair{"lz4", ros::McapCompression::Lz4}}) {
    fs::create_directories(g_out / "mcap");
    ros::McapWriterOptions o;
    o.compression = comp;
    o.chunk_size = 600;
    ros::McapWriter w((g_out / "mcap" / (std::string(name) + ".mcap")).string(), o);
    const auto lidar = w.add_ros2_topic("/points", "sensor_msgs/msg/PointCloud2");
    const auto imu_ch = w.add_ros2_topic("/imu", "sensor_msgs/msg/Imu");
    const auto tf_ch = w.add_ros2_topic("/tf_static", "tf2_msgs/msg/TFMessage");
    w.write(tf_ch, 1, ros::encode(tf));
    for (int k = 0; k < 3; ++k) {
      w.write(lidar, 100 + k * 100, ros::encode(small_cloud2()));
      w.write(imu_ch, 110 + k * 100, ros::encode(imu));
    }
    w.close();
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_seeds DATA_DIR OUT_DIR\n");
    return 2;
  }
  g_data = argv[1];
  g_out = argv[2];
  try {
    message_seeds();
    if (have("kitti00/velodyne/000000.bin")) seed("kitti", "scan.bin", real("kitti00/velodyne/000000.bin").substr(0, 64 * 16));
    if (have("kitti00/labels/000000.label")) seed("kitti", "scan.label", real("kitti00/labels/000000.label").substr(0, 64 * 4));
    if (have("kitti00/calib.txt")) seed("kitti", "calib.txt", real("kitti00/calib.txt"));
    const std::string ply = "rellis3d/frame000104-1581624663_170.ply";
    if (have(ply)) {
      const PointCloud c = first_points(io::read_ply(g_data + "/" + ply).cloud, 24);
      seed("ply", "rellis_le.ply", io::encode_ply(c, io::PlyFormat::BinaryLittleEndian));
      seed("ply", "rellis_be.ply", io::encode_ply(c, io::PlyFormat::BinaryBigEndian, io::PlyTime::Nanoseconds));
      seed("ply", "rellis_ascii.ply", io::encode_ply(c, io::PlyFormat::Ascii));
      fs::create_directories(g_out / "pcd");
      io::write_pcd((g_out / "pcd" / "rellis_binary.pcd").string(), c, io::PcdData::Binary);
      io::write_pcd((g_out / "pcd" / "rellis_ascii.pcd").string(), c, io::PcdData::Ascii);
    }
    for (const char* las : {"forest/lidR_Megaplot.las", "forest/lidR_MixedConifer.las", "forest/TreeLS_pine_plot.las"})
      if (have(las)) seed("las", fs::path(las).filename().string(), cut_las(real(las), 16));
    const std::string pcap = "ouster/OS-1-128_v2.3.0_1024x10_lb_n3.pcap";
    if (have(pcap)) seed("ouster", "os128_head.pcap", cut_pcap(real(pcap), 48 << 10));
    if (have("ouster/OS-1-128_v2.3.0_1024x10.json")) seed("ouster_meta", "os128.json", real("ouster/OS-1-128_v2.3.0_1024x10.json"));
    if (have("rosbag2/tf_example/tf_example.db3")) seed("rosbag2", "tf_example.db3", real("rosbag2/tf_example/tf_example.db3"));
    for (const char* y : {"rosbag2/tf_example/metadata.yaml", "rellis3d/transforms.yaml", "rellis3d/vel2os1.yaml"})
      if (have(y)) seed("yaml", fs::path(y).filename().string(), real(y));
    seed("yaml", "sequence.yaml", to_yaml(io::SequenceMeta{}));
    seed("yaml", "odometry.yaml", "odometry:\n" + to_yaml(odometry::OdometryConfig{}));
    seed("yaml", "map.yaml", to_yaml(map::MapConfig{}));
    seed("yaml", "grid.yaml", to_yaml(grid::GridConfig{}));
    if (have("trajectories/KITTI_00_gt.txt")) seed("text", "kitti_poses.txt", head_lines(real("trajectories/KITTI_00_gt.txt"), 8));
    if (have("kitti00/times.txt")) seed("text", "times.txt", real("kitti00/times.txt"));
    for (const auto& e : fs::directory_iterator(g_data + "/trajectories"))
      if (e.path().filename().string().rfind("fr2_desk", 0) == 0 && e.path().extension() == ".txt") {
        seed("text", e.path().filename().string(), head_lines(read_file(e.path().string()), 8));
        break;
      }
    std::vector<ImuSample> imu(4);
    for (int k = 0; k < 4; ++k) imu[k].t = 0.0025 * k, imu[k].acc = Eigen::Vector3d(0, 0, 9.81);
    fs::create_directories(g_out / "text");
    io::write_imu_csv((g_out / "text" / "imu.csv").string(), imu);
  } catch (const Error& e) {
    std::fprintf(stderr, "make_seeds: error: %s\n", e.message().c_str());
    return 1;
  }
  return 0;
}
