// Fault injection (issue 12): a short simulated sequence, corrupted the way a shaken cable or a
// confused driver corrupts a recording, through `sylva run` / `sylva odometry` / `sylva fuse`.
// Each time sylva must warn (one line per event), keep going (exit 0) and write valid outputs:
// trajectory.tum parses with one pose per processed scan, report.json parses and counts the
// skipped scans, map.ply reads back and map.vdb carries OpenVDB's magic number.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "sylva/io/ply.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/text.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/ros/mcap.hpp"
#include "sylva/ros/sequence_bag.hpp"
#include "sylva_testing.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using sylva::testing::slurp;
using sylva::testing::spit;
using sylva::testing::TempDir;

namespace {

constexpr int kFrames = 30;

int run_sylva(const std::string& args, const TempDir& dir) { return sylva::testing::sylva_cli(args, dir); }

// 30 VLP-16 scans (2 s standing, then driving) with camera images, simulated once.
const std::string& base_sequence() {
  static TempDir dir;
  static const std::string seq = [] {
    const std::string s = dir.file("seq");
    EXPECT_EQ(run_sylva("simulate --preset ugv-trail --lidar vlp16 --frames " + std::to_string(kFrames) +
                        " --seed 5 --camera --out " + s, dir), 0)
        << slurp(dir.file("log"));
    return s;
  }();
  return seq;
}

std::string copy_sequence(const TempDir& dir) {
  const std::string s = dir.file("seq");
  fs::copy(base_sequence(), s, fs::copy_options::recursive);
  return s;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// The outputs of `sylva run` are all there and valid; the report.
json expect_valid_run_outputs(const std::string& out) {
  const json r = json::parse(slurp(out + "/report.json"));
  const std::size_t frames = r["frames"].get<std::size_t>();
  EXPECT_EQ(sylva::io::read_tum(out + "/trajectory.tum").size(), frames);
  EXPECT_GT(sylva::io::read_ply(out + "/map.ply").cloud.size(), 100u);
  const std::string vdb = slurp(out + "/map.vdb");
  EXPECT_GE(vdb.size(), 8u);
  EXPECT_EQ(vdb.substr(0, std::min<std::size_t>(4, vdb.size())), std::string("\x20\x42\x44\x56", 4));  // OpenVDB_MAGIC 0x56444220, little endian
  return r;
}

// Runs `sylva run` on seq; expects exit 0 and `warning` once on stderr; returns the report.
json run_expecting(const std::string& seq, const TempDir& dir, const std::string& warning) {
  const std::string out = dir.file("out");
  EXPECT_EQ(run_sylva("run " + seq + " --out " + out + " --scores labels --no-grid", dir), 0) << slurp(dir.file("log"));
  const std::string log = slurp(dir.file("log"));
  EXPECT_EQ(count(log, warning), 1u) << log;
  EXPECT_EQ(count(log, "sylva: error"), 0u) << log;
  return expect_valid_run_outputs(out);
}

void edit_scan(const std::string& seq, int k, const std::function<void(sylva::PointCloud&)>& f) {
  sylva::PointCloud c = sylva::io::read_sequence_scan(seq, k).cloud;
  f(c);
  sylva::io::write_sequence_scan(seq, k, c);
}

std::vector<std::string> imu_lines(const std::string& seq) {
  std::vector<std::string> out;
  for (auto l : sylva::io::split_lines(slurp(seq + "/imu.csv"))) out.emplace_back(l);
  return out;
}
void write_imu_lines(const std::string& seq, const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  spit(seq + "/imu.csv", text);
}

void expect_one_skip(const json& r, const std::string& reason, std::size_t frame) {
  EXPECT_EQ(r["frames"].get<std::size_t>(), std::size_t(kFrames - 1));
  EXPECT_EQ(r["frames_skipped"]["count"].get<std::size_t>(), 1u);
  EXPECT_EQ(r["frames_skipped"]["by_reason"][reason].get<std::size_t>(), 1u) << r["frames_skipped"].dump();
  EXPECT_EQ(r["frames_skipped"]["frames"][0].get<std::size_t>(), frame);
}

// A bag of the sequence (`sylva convert`) with the messages of `topic` after `t_stop` dropped.
std::string bag_with_topic_stopping(const std::string& seq, const TempDir& dir, const std::string& topic, double t_stop) {
  const std::string full = dir.file("full.mcap"), cut = dir.file("cut.mcap");
  EXPECT_EQ(run_sylva("convert " + seq + " " + full, dir), 0) << slurp(dir.file("log"));
  const sylva::ros::McapReader in(full);
  sylva::ros::McapWriter w(cut);
  std::map<std::uint16_t, std::uint16_t> schema, channel;
  for (const auto& [id, s] : in.schemas()) schema[id] = w.add_schema(s.name, s.encoding, s.data);
  for (const auto& [id, c] : in.channels())
    channel[id] = w.add_channel(c.topic, schema[c.schema_id], c.message_encoding, c.metadata);
  std::size_t dropped = 0;
  in.read_messages({}, [&](const sylva::ros::McapChannel& c, const sylva::ros::McapMessage& m) {
    if (c.topic == topic && double(m.log_time) * 1e-9 > t_stop) return void(++dropped);
    w.write(channel[c.id], m.log_time, m.data, m.publish_time);
  });
  w.close();
  EXPECT_GT(dropped, 0u);
  return cut;
}

double scan_stamp(const std::string& seq, int k) { return sylva::io::read_sequence_scan(seq, k).cloud.stamp; }

}  // namespace

TEST(FaultInjection, ImuGapOfOneSecond) {
  TempDir dir;
  const std::string seq = copy_sequence(dir);
  const double t0 = scan_stamp(seq, 20);  // while driving
  std::vector<std::string> kept;
  for (const auto& l : imu_lines(seq)) {
    const double t = l[0] == 't' ? -1.0 : std::stod(l);
    if (!(t > t0 && t <= t0 + 1.0)) kept.push_back(l);
  }
  write_imu_lines(seq, kept);
  const json r = run_expecting(seq, dir, "IMU gap at scan");
  EXPECT_EQ(r["frames"].get<int>(), kFrames);
  EXPECT_GE(r["imu_gap_frames"].get<int>(), 5);   // ~10 scans lie in the gap
  EXPECT_LE(r["imu_gap_frames"].get<int>(), 10);
}

TEST(FaultInjection, ImuSamplesOutOfOrder) {
  TempDir dir;
  const std::string seq = copy_sequence(dir);
  std::vector<std::string> lines = imu_lines(seq);
  ASSERT_GT(lines.size(), 700u);
  std::swap(lines[300], lines[301]);
  std::rotate(lines.begin() + 500, lines.begin() + 501, lines.begin() + 540);  // one sample 39 late
  write_imu_lines(seq, lines);
  const json r = run_expecting(seq, dir, "IMU samples out of time order");
  EXPECT_EQ(r["frames"].get<int>(), kFrames);
  EXPECT_EQ(r["imu_gap_frames"].get<int>(), 0);  // sorted back: nothing lost
}

TEST(FaultInjection, DuplicatedScan) {
  TempDir dir;
  const std::string seq = copy_sequence(dir);
  fs::copy_file(sylva::io::sequence_scan_path(seq, 12), sylva::io::sequence_scan_path(seq, 13),
                fs::copy_options::overwrite_existing);
  expect_one_skip(run_expecting(seq, dir, "scan 13 skipped: not after the previous scan"), "not after the previous scan", 13);
}

TEST(FaultInjection, DroppedScan) {
  TempDir dir;
  const std::string seq = copy_sequence(dir);
  fs::remove(sylva::io::sequence_scan_path(seq, 14));
  expect_one_skip(run_expecting(seq, dir, "scan 14 skipped: unreadable"), "unreadable", 14);
}

TEST(FaultInjection, ScanWithAllPointsNaN) {
  TempDir dir;
  const std::string seq = copy_sequence(dir);
  edit_scan(seq, 15, [](sylva::PointCloud& c) {
    for (auto& p : c.xyz) p.x() = std::numeric_limits<double>::quiet_NaN();
  });
  expect_one_skip(run_expecting(seq, dir, "scan 15 skipped: too few points (0 finite points)"), "too few points", 15);
}

TEST(FaultInjection, ScanWithTenPoints) {
  TempDir dir;
  const std::string seq = copy_sequence(dir);
  edit_scan(seq, 16, [](sylva::PointCloud& c) { c = sylva::select(c, std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}); });
  expect_one_skip(run_expecting(seq, dir, "scan 16 skipped: too few points (10 finite points)"), "too few points", 16);
}

TEST(FaultInjection, TimeJumpBackwards) {
  TempDir dir;
  const std::string seq = copy_sequence(dir);
  edit_scan(seq, 17, [](sylva::PointCloud& c) { c.stamp -= 5.0; });
  expect_one_skip(run_expecting(seq, dir, "scan 17 skipped: not after the previous scan"), "not after the previous scan", 17);
}

TEST(FaultInjection, CameraImageMissing) {
  TempDir dir;
  const std::string seq = copy_sequence(dir);
  fs::remove(sylva::io::sequence_image_path(seq, 5, false));
  const std::string out = dir.file("fused");
  ASSERT_EQ(run_sylva("fuse " + seq + " --out " + out, dir), 0) << slurp(dir.file("log"));
  const std::string log = slurp(dir.file("log"));
  EXPECT_EQ(count(log, "sylva: warning: camera frame 5 skipped"), 1u) << log;
  const json r = json::parse(slurp(out + "/report.json"));
  EXPECT_EQ(r["frames_skipped"]["count"].get<int>(), 1);
  EXPECT_GT(r["frames"].get<int>(), 1);
  EXPECT_FALSE(fs::exists(out + "/fused/000005.ply"));
  EXPECT_GT(sylva::io::read_ply(out + "/fused/000006.ply").cloud.size(), 0u);
}

TEST(FaultInjection, ImuTopicStops) {
  TempDir dir;
  const std::string seq = copy_sequence(dir);
  const std::string bag = bag_with_topic_stopping(seq, dir, sylva::ros::kImuTopic, scan_stamp(seq, 15));
  const std::string out = dir.file("odo");
  ASSERT_EQ(run_sylva("odometry " + bag + " --out " + out, dir), 0) << slurp(dir.file("log"));
  const std::string log = slurp(dir.file("log"));
  EXPECT_EQ(count(log, std::string("sylva: warning: ") + sylva::ros::kImuTopic + " stops"), 1u) << log;
  EXPECT_EQ(sylva::io::read_tum(out + "/trajectory.tum").size(), std::size_t(kFrames));  // every scan, IMU or not
  const json r = json::parse(slurp(out + "/report.json"));
  EXPECT_GE(r["imu"]["gap_frames"].get<int>(), 5);
}

TEST(FaultInjection, LidarTopicStops) {
  TempDir dir;
  const std::string seq = copy_sequence(dir);
  const std::string bag = bag_with_topic_stopping(seq, dir, sylva::ros::kLidarTopic, scan_stamp(seq, 19) + 0.05);
  const std::string out = dir.file("odo");
  ASSERT_EQ(run_sylva("odometry " + bag + " --out " + out, dir), 0) << slurp(dir.file("log"));
  const std::string log = slurp(dir.file("log"));
  EXPECT_EQ(count(log, std::string("sylva: warning: ") + sylva::ros::kLidarTopic + " stops"), 1u) << log;
  EXPECT_EQ(sylva::io::read_tum(out + "/trajectory.tum").size(), 20u);  // the scans up to the stop
}

// SIGKILL mid-run: the previous run's outputs stay whole (every output is temp + rename).
TEST(FaultInjection, KilledRunKeepsPreviousOutputs) {
  TempDir dir;
  const std::string out = dir.file("out");
  const std::string args = "run " + base_sequence() + " --out " + out + " --scores labels --no-grid";
  ASSERT_EQ(run_sylva(args, dir), 0) << slurp(dir.file("log"));
  std::map<std::string, std::string> before;
  for (const auto& e : fs::directory_iterator(out))
    if (e.is_regular_file()) before[e.path().filename().string()] = slurp(e.path());
  ASSERT_GE(before.size(), 5u);
  for (int delay_ms : {300, 1500}) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const std::string cmd = "exec " + std::string(SYLVA_BINARY) + " --quiet " + args + " >/dev/null 2>&1";
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    if (delay_ms == 300) {  // well before the end of the run: nothing replaced yet
      EXPECT_TRUE(WIFSIGNALED(status));
      for (const auto& [name, bytes] : before) EXPECT_EQ(slurp(out + "/" + name), bytes) << name;
    }
    // Later the kill may fall into the writing of the outputs: each is the old or the new file, whole.
    expect_valid_run_outputs(out);
  }
}
