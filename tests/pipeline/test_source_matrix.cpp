// Every command on every INPUT kind that carries what it needs (issue 19): odometry, classify,
// map, grid and run on a sylva sequence, a KITTI directory, an MCAP bag, a rosbag2 sqlite file and
// an Ouster pcap; classify and fuse on single PLY / PCD / LAS / KITTI .bin scans. The checks are on
// the outputs' contents: the bags are the sequence converted, so their trajectories must equal the
// sequence's; per-point outputs must have one value per input point.
#include <sqlite3.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sylva/io/cloud_io.hpp"
#include "sylva/io/image.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/map/vdb_map.hpp"
#include "sylva/ros/bag.hpp"
#include "sylva_testing.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using sylva::testing::data;
using sylva::testing::slurp;
using sylva::testing::TempDir;

namespace {

constexpr int kFrames = 8;

// A rosbag2 sqlite3 file with the bag's topics and messages (rosbag2's schema, as `ros2 bag record`
// writes it), so that the .db3 reader is fed a file of our own making with known contents.
void write_db3(const std::string& bag_path, const std::string& db3) {
  const auto bag = sylva::ros::open_bag(bag_path);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(db3.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
                         "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
                         "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, "
                         "data BLOB NOT NULL);",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  std::map<std::string, int> ids;
  sqlite3_stmt* t = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", -1, &t, nullptr);
  for (const auto& topic : bag->topics()) {
    ids[topic.name] = int(ids.size()) + 1;
    sqlite3_bind_int(t, 1, ids[topic.name]);
    sqlite3_bind_text(t, 2, topic.name.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(t, 3, topic.type.c_str(), -1, SQLITE_TRANSIENT);
    ASSERT_EQ(sqlite3_step(t), SQLITE_DONE);
    sqlite3_reset(t);
  }
  sqlite3_finalize(t);
  sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr);
  sqlite3_stmt* m = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)", -1, &m, nullptr);
  bag->read({}, [&](const sylva::ros::BagMessage& msg) {
    sqlite3_bind_int(m, 1, ids[msg.topic->name]);
    sqlite3_bind_int64(m, 2, msg.log_time);
    sqlite3_bind_blob(m, 3, msg.data.data(), int(msg.data.size()), SQLITE_TRANSIENT);
    sqlite3_step(m);
    sqlite3_reset(m);
  });
  sqlite3_finalize(m);
  sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
  sqlite3_close(db);
}

// One simulated trail sequence (with camera) and its two bag conversions, shared by all tests.
struct Inputs {
  TempDir dir;
  std::string seq, mcap, db3;
  Inputs() {
    seq = dir.file("seq"), mcap = dir.file("seq.mcap"), db3 = dir.file("seq.db3");
    EXPECT_EQ(sylva::testing::sylva_cli("simulate --preset ugv-trail --frames " + std::to_string(kFrames) +
                                            " --seed 4 --camera --out " + seq, dir), 0);
    EXPECT_EQ(sylva::testing::sylva_cli("convert " + seq + " " + mcap, dir), 0);
    write_db3(mcap, db3);
  }
};
const Inputs& inputs() {
  static const Inputs in;
  return in;
}

json run_ok(const std::string& args, const TempDir& dir, const std::string& out) {
  const int rc = sylva::testing::sylva_cli(args + " --out " + out, dir);
  EXPECT_EQ(rc, 0) << args << "\n" << slurp(dir.file("log"));
  if (rc != 0) return json::object();
  return json::parse(slurp(out + "/report.json"));
}

std::string ouster_pcap() { return data("ouster/OS-1-128_v2.3.0_1024x10_lb_n3.pcap").string(); }
std::string kitti() { return data("kitti00").string(); }

// A config that gives the grid a platform height for sources that do not know it.
std::string robot_height_config(const TempDir& dir) {
  const std::string p = dir.file("grid.yaml");
  sylva::testing::spit(p, "grid:\n  robot_height: 1.1\n");
  return p;
}

}  // namespace

TEST(SourceMatrix, OdometryOnEverySequenceKind) {
  SYLVA_REQUIRE_DATA("kitti00/velodyne/000005.bin");
  SYLVA_REQUIRE_DATA("ouster/OS-1-128_v2.3.0_1024x10_lb_n3.pcap");
  TempDir dir;
  const Inputs& in = inputs();
  run_ok("odometry " + in.seq, dir, dir.file("seq"));
  const sylva::io::Trajectory seq = sylva::io::read_tum(dir.file("seq/trajectory.tum"));
  ASSERT_EQ(seq.size(), std::size_t(kFrames));
  // The bags hold the same scans, IMU and extrinsics: the same trajectory to the bit of a TUM line.
  for (const std::string& bag : {in.mcap, in.db3}) {
    const json r = run_ok("odometry " + bag, dir, dir.file("bag"));
    EXPECT_EQ(r["source"], "ROS 2 bag");
    EXPECT_TRUE(slurp(dir.file("bag/trajectory.tum")) == slurp(dir.file("seq/trajectory.tum"))) << bag;
  }
  const json k = run_ok("odometry " + kitti(), dir, dir.file("kitti"));
  EXPECT_EQ(k["frames"], 6);
  const double kitti_path = sylva::io::path_length(sylva::io::read_tum(dir.file("kitti/trajectory.tum")));
  EXPECT_GT(kitti_path, 2.5);  // the car drives ~0.7 m a frame (shared/data/README.md)
  EXPECT_LT(kitti_path, 5.0);
  const json o = run_ok("odometry " + ouster_pcap(), dir, dir.file("pcap"));
  EXPECT_EQ(o["source"], "Ouster pcap");
  EXPECT_EQ(o["frames"], 3);
  EXPECT_TRUE(o["imu"]["used"].get<bool>());  // the capture's IMU packets
}

TEST(SourceMatrix, ClassifyWritesOneScorePerInputPoint) {
  SYLVA_REQUIRE_DATA("rellis3d/frame000104-1581624663_170.ply");
  SYLVA_REQUIRE_DATA("forest/TreeLS_pine_plot.las");
  SYLVA_REQUIRE_DATA("kitti00/velodyne/000000.bin");
  TempDir dir;
  const std::string ply = data("rellis3d/frame000104-1581624663_170.ply").string(), pcd = dir.file("rellis.pcd");
  ASSERT_EQ(sylva::testing::sylva_cli("convert " + ply + " " + pcd, dir), 0);
  for (const std::string& scan : {ply, pcd, data("forest/TreeLS_pine_plot.las").string(),
                                  data("kitti00/velodyne/000000.bin").string()}) {
    const std::string out = dir.file("c");
    fs::remove_all(out);
    const json r = run_ok("classify " + scan, dir, out);
    EXPECT_EQ(r["source"], "scan file") << scan;
    const std::size_t n = sylva::io::read_cloud(scan).cloud.size();
    const std::string bytes = slurp(out + "/scores/000000.bin");
    ASSERT_EQ(bytes.size(), n * sizeof(float)) << scan;
    std::size_t scored = 0;
    for (std::size_t i = 0; i < n; ++i) {
      float s;
      std::memcpy(&s, bytes.data() + i * sizeof(float), sizeof s);
      if (std::isnan(s)) continue;
      ASSERT_TRUE(s >= 0.f && s <= 1.f) << scan;
      ++scored;
    }
    // The LAS plot's heights are 49-69 m above its origin, beyond the network's 60 m range gate.
    if (scan.find(".las") == std::string::npos) EXPECT_GT(scored, n / 3) << scan;
    EXPECT_EQ(fs::file_size(out + "/labels/000000.bin"), n) << scan;
  }
}

TEST(SourceMatrix, ClassifyEvaluatesWhereTheSourceHasLabels) {
  SYLVA_REQUIRE_DATA("kitti00/labels/000000.label");
  SYLVA_REQUIRE_DATA("ouster/OS-1-128_v2.3.0_1024x10_lb_n3.pcap");
  TempDir dir;
  const Inputs& in = inputs();
  json r = run_ok("classify " + in.seq + " --frames 2", dir, dir.file("seq"));
  EXPECT_GT(r["classification"]["miou"].get<double>(), 50.0);  // simulated labels
  EXPECT_EQ(fs::file_size(dir.file("seq/scores/000001.bin")),
            sylva::io::read_sequence_scan(in.seq, 1).cloud.size() * sizeof(float));
  r = run_ok("classify " + kitti() + " --frames 3", dir, dir.file("kitti"));
  EXPECT_TRUE(r["classification"]["iou"].contains("ground"));  // SemanticKITTI labels, data/classes/semantickitti.yaml
  EXPECT_GT(r["classification"]["iou"]["ground"].get<double>(), 50.0);
  // The bag written from the sequence carries the point labels: the same scores, the same metrics.
  const json seq_metrics = run_ok("classify " + in.seq + " --frames 2", dir, dir.file("seq"))["classification"];
  r = run_ok("classify " + in.mcap + " --frames 2", dir, dir.file("bag"));
  EXPECT_EQ(r["classification"], seq_metrics);
  EXPECT_TRUE(slurp(dir.file("bag/scores/000001.bin")) == slurp(dir.file("seq/scores/000001.bin")));
  r = run_ok("classify " + ouster_pcap() + " --frames 2", dir, dir.file("pcap"));
  EXPECT_FALSE(r.contains("classification"));  // no truth in a capture
  EXPECT_TRUE(fs::exists(dir.file("pcap/scores/000001.bin")));
}

TEST(SourceMatrix, MapAndRunOnEverySequenceKind) {
  SYLVA_REQUIRE_DATA("kitti00/velodyne/000005.bin");
  SYLVA_REQUIRE_DATA("ouster/OS-1-128_v2.3.0_1024x10_lb_n3.pcap");
  TempDir dir;
  const Inputs& in = inputs();
  const std::string cfg = robot_height_config(dir);
  for (const std::string& src : {in.seq, in.mcap, in.db3, kitti(), ouster_pcap()}) {
    const std::string out = dir.file("map");
    fs::remove_all(out);
    json r = run_ok("map " + src + " --frames 3", dir, out);
    const sylva::map::VdbMap vdb = sylva::map::VdbMap::load(out + "/map.vdb");
    EXPECT_EQ(vdb.num_occupied(), r["map"]["voxels_occupied"].get<std::size_t>()) << src;
    EXPECT_GT(vdb.num_occupied(), 10000u) << src;
    fs::remove_all(out);
    r = run_ok("run " + src + " --frames 3 --config " + cfg, dir, out);
    for (const char* f : {"trajectory.tum", "map.vdb", "map.ply", "traversability.png", "report.html"})
      EXPECT_TRUE(fs::exists(out + "/" + f)) << src << " " << f;
    EXPECT_EQ(sylva::io::read_tum(out + "/trajectory.tum").size(), 3u) << src;
    EXPECT_TRUE(fs::exists(out + "/layers/merged.npy")) << src;  // the grid ran on every kind
    for (const char* s : {"odometry", "classification", "mapping", "grid"}) EXPECT_TRUE(r["timing_ms"].contains(s)) << src << s;
  }
}

TEST(SourceMatrix, GridOnEverySequenceKind) {
  SYLVA_REQUIRE_DATA("kitti00/velodyne/000005.bin");
  SYLVA_REQUIRE_DATA("ouster/OS-1-128_v2.3.0_1024x10_lb_n3.pcap");
  TempDir dir;
  const Inputs& in = inputs();
  const std::string cfg = robot_height_config(dir);
  const json seq = run_ok("grid " + in.seq + " --semantics camera", dir, dir.file("seq"));
  EXPECT_GT(seq["fusion"]["projected_points"].get<std::size_t>(), 1000u);
  EXPECT_TRUE(seq["grid"].contains("obstacle_recall"));  // the simulator's truth
  // The bag of the same sequence (its labels, no camera, no truth, no robot height).
  // Without evaluation the sequence's grid is not anchored to the simulator's frame: the same grid.
  const json labels = run_ok("grid " + in.seq + " --no-eval", dir, dir.file("labels"));
  EXPECT_FALSE(labels["grid"].contains("obstacle_recall"));
  const json bag = run_ok("grid " + in.mcap + " --config " + cfg, dir, dir.file("bag"));
  EXPECT_TRUE(slurp(dir.file("bag/layers/merged.npy")) == slurp(dir.file("labels/layers/merged.npy")));
  const json geometry = run_ok("grid " + in.mcap + " --semantics geometry --config " + cfg, dir, dir.file("geometry"));
  EXPECT_EQ(geometry["semantics"], "geometry");
  EXPECT_TRUE(slurp(dir.file("geometry/layers/elevation.npy")) == slurp(dir.file("labels/layers/elevation.npy")));
  // SemanticKITTI labels on frames 0-2 only: the later frames feed the geometry.
  run_ok("grid " + kitti() + " --semantics labels --config " + cfg, dir, dir.file("kitti"));
  EXPECT_TRUE(fs::exists(dir.file("kitti/layers/obstacle.npy")));
  // Labels where the source has none: one error line.
  EXPECT_EQ(sylva::testing::sylva_cli("grid " + ouster_pcap() + " --config " + cfg + " --out " + dir.file("x"), dir), 1);
  const std::string log = slurp(dir.file("log"));
  EXPECT_NE(log.find("sylva: error: grid semantics from labels need per-point labels"), std::string::npos) << log;
}

TEST(SourceMatrix, FuseOnSingleScansAndSequences) {
  SYLVA_REQUIRE_DATA("rellis3d/000104.bin");
  TempDir dir;
  const std::string r = data("rellis3d").string();
  const std::string camera = " --image " + r + "/frame000104-1581624663_149.jpg --intrinsics " + r +
                             "/camera_info.txt --extrinsic " + r + "/transforms.yaml --invert-extrinsic --labels " + r +
                             "/frame000104-1581624663_149.png --class-map " SYLVA_SOURCE_DIR "/data/classes/rellis3d.yaml";
  const std::string ply = r + "/frame000104-1581624663_170.ply", pcd = dir.file("rellis.pcd");
  ASSERT_EQ(sylva::testing::sylva_cli("convert " + ply + " " + pcd, dir), 0);
  for (const std::string& scan : {r + "/000104.bin", ply, pcd}) {
    const std::string out = dir.file("f");
    fs::remove_all(out);
    const json j = run_ok("fuse " + scan + camera, dir, out);
    EXPECT_GT(j["fusion"]["projected_points"].get<std::size_t>(), 5000u) << scan;
    EXPECT_EQ(sylva::io::read_cloud(out + "/fused.ply").cloud.size(), sylva::io::read_cloud(scan).cloud.size()) << scan;
  }
  const json s = run_ok("fuse " + inputs().seq + " --frames 3", dir, dir.file("seq"));
  EXPECT_EQ(s["frames"], 3);
  EXPECT_GT(s["fusion"]["label_agreement"].get<double>(), 0.9);  // the simulator's class images vs its point labels
  EXPECT_TRUE(fs::exists(dir.file("seq/overlay/000002.png")));
}
