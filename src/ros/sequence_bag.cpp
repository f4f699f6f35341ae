#include "sylva/ros/sequence_bag.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <optional>
#include <set>

#include "sylva/core/error.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/ros/bag.hpp"
#include "sylva/ros/mcap.hpp"
#include "sylva/ros/messages.hpp"

namespace sylva::ros {
namespace fs = std::filesystem;

namespace {

// The pose array's numbers verbatim (no renormalisation), so reading gives the same SE3.
Transform transform_of(const io::PoseArray& p) {
  return {{p[0], p[1], p[2]}, {p[3], p[4], p[5], p[6]}};
}

SE3 se3_of(const Transform& t) {
  return SE3(Eigen::Quaterniond(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z),
             Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z));
}

std::uint64_t log_ns(double stamp) { return std::uint64_t(std::max<std::int64_t>(0, to_nanoseconds(from_seconds(stamp)))); }

}  // namespace

SequenceBagSummary write_sequence_bag(const std::string& dir, const std::string& mcap_path, TimeField time) {
  const io::SequenceMeta meta = io::read_sequence_meta(dir);
  const fs::path imu_path = fs::path(dir) / "imu.csv";
  const std::vector<ImuSample> imu = fs::exists(imu_path) ? io::read_imu_csv(imu_path.string()) : std::vector<ImuSample>{};
  McapWriter w(mcap_path);
  const auto tf_ch = w.add_ros2_topic("/tf_static", TFMessage::type);
  const auto lidar_ch = w.add_ros2_topic(kLidarTopic, PointCloud2::type);
  const auto imu_ch = w.add_ros2_topic(kImuTopic, Imu::type);
  SequenceBagSummary s;
  std::size_t next_imu = 0;
  auto write_imu_until = [&](double t) {
    for (; next_imu < imu.size() && imu[next_imu].t <= t; ++next_imu) {
      Imu m;
      m.header = {from_seconds(imu[next_imu].t), kImuFrame};
      m.orientation_covariance[0] = -1;  // "no orientation estimate" (REP 145)
      m.angular_velocity = {imu[next_imu].gyro.x(), imu[next_imu].gyro.y(), imu[next_imu].gyro.z()};
      m.linear_acceleration = {imu[next_imu].acc.x(), imu[next_imu].acc.y(), imu[next_imu].acc.z()};
      w.write(imu_ch, log_ns(imu[next_imu].t), encode(m));
      ++s.imu_samples;
    }
  };
  PointCloud2Options opt;
  opt.time = time;
  for (int k = 0; k < meta.frames; ++k) {
    const PointCloud cloud = io::read_sequence_scan(dir, k).cloud;
    if (k == 0) {
      TFMessage tf;
      const Time t0 = from_seconds(cloud.stamp);
      tf.transforms.push_back({{t0, kBaseFrame}, kLidarFrame, transform_of(meta.lidar.T_base_lidar)});
      tf.transforms.push_back({{t0, kBaseFrame}, kImuFrame, transform_of(meta.imu.T_base_imu)});
      w.write(tf_ch, log_ns(cloud.stamp), encode(tf));
    }
    write_imu_until(cloud.stamp);
    w.write(lidar_ch, log_ns(cloud.stamp), encode(to_point_cloud2(cloud, kLidarFrame, opt)));
    ++s.scans;
    s.points += cloud.size();
  }
  write_imu_until(1e300);
  w.close();
  return s;
}

BagFrames read_bag_frames(const std::string& path, const std::string& lidar_topic, const std::string& imu_topic) {
  const auto bag = open_bag(path);
  BagFrames f;
  f.lidar_topic = pick_topic(*bag, PointCloud2::type, lidar_topic, "--lidar-topic", path);
  if (f.lidar_topic.empty()) throw Error("the bag has no sensor_msgs/msg/PointCloud2 topic", path);
  f.imu_topic = pick_topic(*bag, Imu::type, imu_topic, "--imu-topic", path);
  std::set<std::string> topics{f.lidar_topic};
  if (!f.imu_topic.empty()) topics.insert(f.imu_topic);
  const bool have_static = bag->topic("/tf_static") && bag->topic("/tf_static")->type == TFMessage::type;
  if (have_static) topics.insert("/tf_static");

  std::map<std::string, std::pair<std::string, Transform>> parent;  // child -> (parent, T_parent_child)
  std::vector<std::pair<double, std::string>> scans;
  std::map<std::string, std::size_t> damaged;  // per topic: messages that do not decode, skipped
  bag->read(topics, [&](const BagMessage& m) {
    try {
      if (m.topic->name == f.lidar_topic) {
        const Header h = decode_header(m.data, m.topic->name);
        if (f.lidar_frame.empty()) f.lidar_frame = h.frame_id;
        scans.emplace_back(to_seconds(h.stamp), std::string(m.data));
      } else if (m.topic->name == f.imu_topic) {
        const Imu msg = decode<Imu>(m.data, m.topic->name);
        if (f.imu_frame.empty()) f.imu_frame = msg.header.frame_id;
        ImuSample s;
        s.t = to_seconds(msg.header.stamp);
        s.acc = {msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z};
        s.gyro = {msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z};
        f.imu.push_back(s);
      } else {
        for (const auto& t : decode<TFMessage>(m.data, m.topic->name).transforms)
          parent[t.child_frame_id] = {t.header.frame_id, t.transform};
      }
    } catch (const Error&) {
      ++damaged[m.topic->name];
    }
  });
  for (const auto& [topic, n] : damaged)
    f.warnings.push_back(std::to_string(n) + " damaged message(s) on " + topic + " skipped");
  if (scans.empty()) throw Error("topic " + f.lidar_topic + " holds no messages", path);
  std::stable_sort(scans.begin(), scans.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [t, msg] : scans) {
    f.scan_stamps.push_back(t);
    f.scan_messages.push_back(std::move(msg));
  }
  std::stable_sort(f.imu.begin(), f.imu.end(), [](const ImuSample& a, const ImuSample& b) { return a.t < b.t; });
  // A topic that stops (a cable shaken loose): the run goes on with what is there; say so.
  constexpr double kStopped = 1.0;  // s; ten scan periods of a 10 Hz lidar
  if (!f.imu_topic.empty()) {
    const double imu_end = f.imu.empty() ? -1e300 : f.imu.back().t, scan_end = f.scan_stamps.back();
    char line[192];
    if (imu_end < scan_end - kStopped) {
      std::snprintf(line, sizeof line, "%s stops %.1f s before the last scan: constant-velocity prediction after it",
                    f.imu_topic.c_str(), f.imu.empty() ? 0.0 : scan_end - imu_end);
      f.warnings.push_back(line);
    } else if (scan_end < imu_end - kStopped) {
      std::snprintf(line, sizeof line, "%s stops %.1f s before the IMU: the run ends at its last scan", f.lidar_topic.c_str(),
                    imu_end - scan_end);
      f.warnings.push_back(line);
    }
  }

  // T_root_frame along /tf_static; the lidar's root is the base frame.
  auto chain = [&](const std::string& frame, std::string& root) {
    std::optional<SE3> T;
    root = frame;
    for (int hops = 0; parent.count(root) && hops < 64; ++hops) {
      const auto& [p, tr] = parent.at(root);
      T = T ? se3_of(tr) * *T : se3_of(tr);  // first hop taken verbatim
      root = p;
    }
    return T;
  };
  std::string lidar_root, imu_root;
  const auto Tl = chain(f.lidar_frame, lidar_root);
  const auto Ti = f.imu_frame.empty() ? std::optional<SE3>() : chain(f.imu_frame, imu_root);
  f.base_frame = lidar_root;
  if (Tl) f.T_base_lidar = *Tl;
  else f.notes.push_back("no /tf_static transform for the lidar frame '" + f.lidar_frame + "': base = lidar");
  if (!f.imu_topic.empty()) {
    if (Ti && imu_root == lidar_root) f.T_base_imu = *Ti;
    else if (f.imu_frame == lidar_root) f.T_base_imu = SE3();
    else f.notes.push_back("no /tf_static path from '" + lidar_root + "' to the IMU frame '" + f.imu_frame + "': identity assumed");
  }
  return f;
}

PointCloud decode_scan(const BagFrames& f, std::size_t k) {
  const std::string where = f.lidar_topic + " message " + std::to_string(k);
  return to_point_cloud(decode<PointCloud2>(f.scan_messages.at(k), where), where);
}

}  // namespace sylva::ros
