// The real bags in ../shared/data/rosbag2. Expected counts were read independently:
// tf_example with python3's sqlite3 module (SELECT topic, COUNT(*) ... GROUP BY topic_id),
// nav2_turtlebot.mcap with @mcap/core's McapStreamReader (tests/ros/js/check.mjs).
#include <gtest/gtest.h>

#include <map>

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
