// The real bags in ../shared/data/rosbag2. Expected counts were read independently:
// tf_example with python3's sqlite3 module (SELECT topic, COUNT(*) ... GROUP BY topic_id),
// nav2_turtlebot.mcap with @mcap/core's McapStreamReader (tests/ros/js/check.mjs).
#include <sys/wait.h>

#include <algorithm>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sylva/ros/bag.hpp"
#include "sylva/ros/messages.hpp"
#include "sylva_testing.hpp"

using namespace sylva::ros;
using sylva::testing::data;
using sylva::testing::error_of;

namespace {
std::map<std::string, std::pair<std::string, std::uint64_t>> topics_of(const Bag& bag) {
  std::map<std::string, std::pair<std::string, std::uint64_t>> m;
  for (const auto& t : bag.topics()) m[t.name] = {t.type, t.message_count};
  return m;
}
}  // namespace

TEST(RealBags, Nav2TurtlebotMcap) {
  SYLVA_REQUIRE_DATA("rosbag2/nav2_turtlebot.mcap");
  const auto bag = open_bag(data("rosbag2/nav2_turtlebot.mcap").string());
  const auto t = topics_of(*bag);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t.at("/odom"), std::make_pair(std::string("nav_msgs/msg/Odometry"), std::uint64_t(2639)));
  EXPECT_EQ(t.at("/tf"), std::make_pair(std::string("tf2_msgs/msg/TFMessage"), std::uint64_t(5422)));
  EXPECT_EQ(t.at("/tf_static"), std::make_pair(std::string("tf2_msgs/msg/TFMessage"), std::uint64_t(1)));
  EXPECT_EQ(t.at("/amcl_pose"),
            std::make_pair(std::string("geometry_msgs/msg/PoseWithCovarianceStamped"), std::uint64_t(135)));
  // Every message decodes; read counts agree with the summary's statistics.
  std::map<std::string, std::uint64_t> n;
  std::int64_t last_odom_ns = 0;
  bag->read({}, [&](const BagMessage& m) {
    ++n[m.topic->name];
    if (m.topic->type == Odometry::type) {
      const Odometry o = decode<Odometry>(m.data, m.topic->name);
      EXPECT_EQ(o.header.frame_id, "odom");
      EXPECT_NEAR(o.pose.orientation.x * o.pose.orientation.x + o.pose.orientation.y * o.pose.orientation.y +
                      o.pose.orientation.z * o.pose.orientation.z + o.pose.orientation.w * o.pose.orientation.w,
                  1.0, 1e-6);
      last_odom_ns = to_nanoseconds(o.header.stamp);
    } else if (m.topic->type == TFMessage::type) {
      EXPECT_FALSE(decode<TFMessage>(m.data, m.topic->name).transforms.empty());
    } else {
      decode<PoseWithCovarianceStamped>(m.data, m.topic->name);
    }
  });
  EXPECT_EQ(n["/odom"], 2639u);
  EXPECT_EQ(n["/tf"], 5422u);
  EXPECT_EQ(n["/amcl_pose"], 135u);
  EXPECT_GT(last_odom_ns, 0);
  EXPECT_EQ(bag->storage()["index"], "summary");
}

TEST(RealBags, TfExampleSqlite) {
  SYLVA_REQUIRE_DATA("rosbag2/tf_example");
  for (const char* p : {"rosbag2/tf_example", "rosbag2/tf_example/tf_example.db3"}) {
    const auto bag = open_bag(data(p).string());
    const auto t = topics_of(*bag);
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t.at("/tf"), std::make_pair(std::string("tf2_msgs/msg/TFMessage"), std::uint64_t(517)));
    EXPECT_EQ(t.at("/tf_static"), std::make_pair(std::string("tf2_msgs/msg/TFMessage"), std::uint64_t(1)));
    std::size_t statics = 0, n = 0;
    std::int64_t prev = 0;
    bag->read({"/tf_static", "/tf"}, [&](const BagMessage& m) {
      EXPECT_GE(m.log_time, prev);  // time order
      prev = m.log_time;
      const TFMessage tf = decode<TFMessage>(m.data, m.topic->name);
      if (m.topic->name == "/tf_static") statics += tf.transforms.size();
      ++n;
    });
    EXPECT_EQ(n, 518u);
    EXPECT_GT(statics, 0u);
  }
  EXPECT_FALSE(open_bag(data("rosbag2/tf_example").string())->storage().contains("metadata_count_mismatch"));
}

TEST(RealBags, TruncatedRealFilesAreErrors) {
  SYLVA_REQUIRE_DATA("rosbag2/nav2_turtlebot.mcap");
  sylva::testing::TempDir dir;
  const auto src = data("rosbag2/nav2_turtlebot.mcap");
  for (std::size_t keep : {std::size_t(30), std::size_t(4000), std::size_t(250000)}) {
    const std::string p = sylva::testing::truncated_copy(src, keep, dir, "cut.mcap");
    EXPECT_NE(error_of([&] { open_bag(p); }), "no error") << keep;
  }
  const std::string db = sylva::testing::truncated_copy(data("rosbag2/tf_example/tf_example.db3"), 5000, dir, "cut.db3");
  EXPECT_NE(error_of([&] {
              const auto bag = open_bag(db);
              bag->read({}, [](const BagMessage&) {});
            }),
            "no error");
  sylva::testing::spit(dir.file("fake.db3"), "hello");
  EXPECT_NE(error_of([&] { open_bag(dir.file("fake.db3")); }).find("not an sqlite3"), std::string::npos);
}

namespace {
std::string run_sylva(const std::string& args, int& code) {
  sylva::testing::TempDir dir;
  const std::string cmd = std::string(SYLVA_BINARY) + " " + args + " >" + dir.file("out") + " 2>" + dir.file("err");
  const int status = std::system(cmd.c_str());
  code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return sylva::testing::slurp(dir.file("out")) + sylva::testing::slurp(dir.file("err"));
}
}  // namespace

// The acceptance commands, through the CLI.
TEST(RealBags, SylvaInfoJson) {
  SYLVA_REQUIRE_DATA("rosbag2/nav2_turtlebot.mcap");
  SYLVA_REQUIRE_DATA("ouster/OS-1-128_v2.3.0_1024x10_lb_n3.pcap");
  int code = -1;
  auto j = nlohmann::json::parse(run_sylva("info " + data("rosbag2/nav2_turtlebot.mcap").string() + " --json", code));
  EXPECT_EQ(code, 0);
  EXPECT_EQ(j["kind"], "mcap");
  EXPECT_EQ(j["topics"].size(), 4u);
  EXPECT_EQ(j["messages"], 8197);
  j = nlohmann::json::parse(run_sylva("info " + data("rosbag2/tf_example").string() + " --json", code));
  EXPECT_EQ(code, 0);
  EXPECT_EQ(j["kind"], "rosbag2");
  EXPECT_EQ(j["topics"][1]["name"], "/tf");
  EXPECT_EQ(j["topics"][1]["message_count"], 517);
  j = nlohmann::json::parse(run_sylva("info " + data("ouster/OS-1-128_v2.3.0_1024x10_lb_n3.pcap").string() + " --json", code));
  EXPECT_EQ(code, 0);
  EXPECT_EQ(j["scans"], 3);
  EXPECT_EQ(j["scan_list"][2]["points"], 107532);
  EXPECT_EQ(j["imu"]["samples"], 30);
  // A cut bag: exit 1 and one line "sylva: error: ... (path)".
  sylva::testing::TempDir dir;
  const std::string cut = sylva::testing::truncated_copy(data("rosbag2/nav2_turtlebot.mcap"), 3000, dir, "cut.mcap");
  const std::string err = run_sylva("info " + cut, code);
  EXPECT_EQ(code, 1);
  EXPECT_EQ(err.rfind("sylva: error: ", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

// A rosbag2 directory whose storage is MCAP (the default since Iron).
TEST(RealBags, Rosbag2DirectoryWithMcapStorage) {
  SYLVA_REQUIRE_DATA("rosbag2/nav2_turtlebot.mcap");
  sylva::testing::TempDir dir;
  std::filesystem::copy_file(data("rosbag2/nav2_turtlebot.mcap"), dir.path() / "nav2_0.mcap");
  sylva::testing::spit(dir.path() / "metadata.yaml",
                       "rosbag2_bagfile_information:\n  version: 8\n  storage_identifier: mcap\n"
                       "  relative_file_paths:\n    - nav2_0.mcap\n  topics_with_message_count:\n"
                       "    - topic_metadata:\n        name: /odom\n        type: nav_msgs/msg/Odometry\n"
                       "      message_count: 2000\n");
  const auto bag = open_bag(dir.path().string());
  EXPECT_EQ(bag->topic("/odom")->message_count, 2639u);
  // metadata.yaml says 2000: reported, the storage's count wins.
  const auto s = bag->storage();
  ASSERT_TRUE(s.contains("metadata_count_mismatch"));
  EXPECT_EQ(s["metadata_count_mismatch"][0]["metadata_yaml"], 2000);
  std::size_t n = 0;
  bag->read({"/odom"}, [&](const BagMessage&) { ++n; });
  EXPECT_EQ(n, 2639u);
}
