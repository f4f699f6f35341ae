// MCAP writer -> reader round trips in every compression, with the summary, without it,
// with it damaged, and truncated / corrupted files.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "sylva/io/byte_reader.hpp"
#include "sylva/ros/bag.hpp"
#include "sylva/ros/mcap.hpp"
#include "sylva/ros/messages.hpp"
#include "sylva_testing.hpp"

using namespace sylva::ros;
using sylva::testing::error_of;
using sylva::testing::slurp;
using sylva::testing::spit;
using sylva::testing::TempDir;

namespace {

// 300 Odometry messages on /odom and 150 TFMessages on /tf, small chunks so there are many.
void write_bag(const std::string& path, McapCompression c) {
  McapWriterOptions opt;
  opt.compression = c;
  opt.chunk_size = 8 << 10;
  McapWriter w(path, opt);
  const auto odom = w.add_ros2_topic("/odom", "nav_msgs/msg/Odometry");
  const auto tf = w.add_ros2_topic("/tf", "tf2_msgs/msg/TFMessage");
  for (int k = 0; k < 300; ++k) {
    Odometry o;
    o.header.stamp = from_nanoseconds(1000000000LL + k * 10000000LL);
    o.header.frame_id = "odom";
    o.pose.position.x = k;
    w.write(odom, std::uint64_t(to_nanoseconds(o.header.stamp)), encode(o));
    if (k % 2 == 0) {
      TFMessage m;
      m.transforms.push_back({o.header, "base_link", {{double(k), 0, 0}, {0, 0, 0, 1}}});
      w.write(tf, std::uint64_t(to_nanoseconds(o.header.stamp)), encode(m));
    }
  }
  w.close();
}

void expect_contents(const McapReader& r) {
  ASSERT_EQ(r.channels().size(), 2u);
  EXPECT_EQ(r.channels().at(0).topic, "/odom");
  EXPECT_EQ(r.schemas().at(r.channels().at(0).schema_id).name, "nav_msgs/msg/Odometry");
  EXPECT_EQ(r.schemas().at(r.channels().at(0).schema_id).encoding, "ros2msg");
  EXPECT_EQ(r.message_counts().at(0), 300u);
  EXPECT_EQ(r.message_counts().at(1), 150u);
  EXPECT_EQ(r.start_time(), 1000000000u);
  EXPECT_EQ(r.end_time(), 1000000000u + 299u * 10000000u);
  std::vector<double> xs;
  r.read_messages({0}, [&](const McapChannel& ch, const McapMessage& m) {
    EXPECT_EQ(ch.topic, "/odom");
    xs.push_back(decode<Odometry>(m.data, "odom").pose.position.x);
  });
  ASSERT_EQ(xs.size(), 300u);
  for (int k = 0; k < 300; ++k) EXPECT_EQ(xs[k], k);
  std::size_t all = 0;
  r.read_messages({}, [&](const McapChannel&, const McapMessage&) { ++all; });
  EXPECT_EQ(all, 450u);
}

}  // namespace

TEST(Mcap, RoundTripEveryCompression) {
  TempDir dir;
  for (auto c : {McapCompression::Zstd, McapCompression::Lz4, McapCompression::None}) {
    const std::string p = dir.file("b.mcap");
    write_bag(p, c);
    const McapReader r(p);
    EXPECT_EQ(r.index_used(), "summary");
    EXPECT_GT(r.chunks(), 5u);
    EXPECT_EQ(r.profile(), "ros2");
    expect_contents(r);
  }
}

TEST(Mcap, WithoutSummaryTheScanFindsEverything) {
  TempDir dir;
  const std::string p = dir.file("b.mcap");
  write_bag(p, McapCompression::Zstd);
  std::string b = slurp(p);
  // Footer.summary_start = 0: "no summary section".
  const std::size_t footer = b.size() - 8 - 29;
  ASSERT_EQ(b[footer], 0x02);
  for (int k = 0; k < 8; ++k) b[footer + 9 + k] = 0;
  const McapReader r(b, "nosummary");
  EXPECT_EQ(r.index_used(), "linear scan");
  expect_contents(r);
}

TEST(Mcap, DamagedSummaryFallsBackToTheScan) {
  TempDir dir;
  const std::string p = dir.file("b.mcap");
  write_bag(p, McapCompression::Lz4);
  std::string b = slurp(p);
  const sylva::io::ByteReader br(b, "x");
  const std::uint64_t summary_start = br.read<std::uint64_t>(b.size() - 8 - 29 + 9);
  // Point the summary 3 bytes off: its records no longer parse.
  std::string shifted = b;
  const std::uint64_t bad = summary_start + 3;
  std::memcpy(shifted.data() + shifted.size() - 8 - 29 + 9, &bad, 8);
  const McapReader r1(shifted, "shifted");
  EXPECT_EQ(r1.index_used(), "linear scan");
  expect_contents(r1);
  // Cut the file inside the summary (data section intact, no footer): the scan reads it.
  const McapReader r2(b.substr(0, std::size_t(summary_start)), "cut at summary");
  EXPECT_EQ(r2.index_used(), "linear scan");
  expect_contents(r2);
}

TEST(Mcap, TruncatedAndCorruptFilesAreErrors) {
  TempDir dir;
  const std::string p = dir.file("b.mcap");
  write_bag(p, McapCompression::Zstd);
  const std::string b = slurp(p);
  EXPECT_NE(error_of([&] { McapReader(b.substr(0, 5), "t"); }).find("bad magic"), std::string::npos);
  EXPECT_NE(error_of([&] { McapReader("not an mcap at all", "t"); }).find("bad magic"), std::string::npos);
  for (std::size_t keep : {std::size_t(20), std::size_t(100), b.size() / 3, b.size() / 2}) {
    const std::string msg = error_of([&] { McapReader(b.substr(0, keep), "cut"); });
    EXPECT_NE(msg.find("truncated"), std::string::npos) << keep << ": " << msg;
  }
  // Cut inside the summary: the data section ends at DataEnd and is read whole.
  EXPECT_EQ(McapReader(b.substr(0, b.size() - 200), "cut in summary").index_used(), "linear scan");
  // One flipped byte inside the first chunk's compressed payload.
  std::string flipped = b;
  flipped[200] = char(flipped[200] ^ 0x5a);
  const std::string msg = error_of([&] {
    McapReader r(flipped, "flipped");
    r.read_messages({}, [](const McapChannel&, const McapMessage&) {});
  });
  EXPECT_NE(msg, "no error");
  EXPECT_NE(msg.find("flipped"), std::string::npos) << msg;
}

TEST(Mcap, WriterLeavesNothingWithoutClose) {
  TempDir dir;
  const std::string p = dir.file("b.mcap");
  {
    McapWriter w(p);
    w.add_ros2_topic("/odom", "nav_msgs/msg/Odometry");
  }
  EXPECT_FALSE(std::filesystem::exists(p));
  EXPECT_FALSE(std::filesystem::exists(p + ".sylva-tmp"));
  McapWriter w(p);
  EXPECT_NE(error_of([&] { w.write(3, 0, "x"); }).find("unknown MCAP channel"), std::string::npos);
  EXPECT_NE(error_of([&] { w.add_ros2_topic("/x", "foo_msgs/msg/Bar"); }).find("no ros2msg definition"), std::string::npos);
}

TEST(Bag, PickTopicByType) {
  TempDir dir;
  const std::string p = dir.file("b.mcap");
  {
    McapWriter w(p);
    w.add_ros2_topic("/a/points", "sensor_msgs/msg/PointCloud2");
    w.add_ros2_topic("/b/points", "sensor_msgs/msg/PointCloud2");
    w.add_ros2_topic("/imu", "sensor_msgs/msg/Imu");
    w.close();
  }
  const auto bag = open_bag(p);
  EXPECT_EQ(pick_topic(*bag, "sensor_msgs/msg/Imu", "", "--imu-topic", p), "/imu");
  EXPECT_EQ(pick_topic(*bag, "sensor_msgs/msg/PointCloud2", "/b/points", "--lidar-topic", p), "/b/points");
  const std::string msg = error_of([&] { pick_topic(*bag, "sensor_msgs/msg/PointCloud2", "", "--lidar-topic", p); });
  EXPECT_NE(msg.find("/a/points, /b/points"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--lidar-topic"), std::string::npos);
  EXPECT_NE(error_of([&] { pick_topic(*bag, "sensor_msgs/msg/Imu", "/a/points", "--imu-topic", p); }).find("is sensor_msgs/msg/PointCloud2"),
            std::string::npos);
  EXPECT_EQ(pick_topic(*bag, "sensor_msgs/msg/Image", "", "--camera-topic", p), "");
}

// Random byte flips and cuts: every outcome is a clean read or a sylva::Error.
TEST(Mcap, RandomCorruptionNeverCrashes) {
  TempDir dir;
  const std::string p = dir.file("b.mcap");
  write_bag(p, McapCompression::Lz4);
  const std::string b = slurp(p);
  std::mt19937 rng(7);
  std::size_t errors = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::string bad = b;
    const int flips = 1 + int(rng() % 4);
    for (int k = 0; k < flips; ++k) bad[rng() % bad.size()] = char(rng());
    if (trial % 3 == 0) bad.resize(rng() % bad.size());
    try {
      McapReader r(bad, "fuzz");
      r.read_messages({}, [](const McapChannel& ch, const McapMessage& m) {
        if (ch.topic == "/odom") decode<Odometry>(m.data, "odom");
        else decode<TFMessage>(m.data, "tf");
      });
    } catch (const sylva::Error&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 50u);
}

// Found by fuzz_mcap (issue 12): a chunk record claiming 2.9 GB for a few kB of zstd made the
// reader allocate the claim. The claim is now checked against the compressed bytes first.
TEST(Mcap, ChunkClaimingMoreThanItsBytesCanHoldIsAnError) {
  TempDir dir;
  for (const auto c : {McapCompression::Zstd, McapCompression::Lz4}) {
    const std::string p = dir.file("b.mcap");
    write_bag(p, c);
    std::string b = slurp(p);
    // The first record after the magic and the header is the first chunk (opcode 0x06):
    // opcode, u64 length, u64 start, u64 end, then the u64 uncompressed size.
    const sylva::io::ByteReader r(b, "b");
    const std::size_t chunk = 8 + 1 + 8 + r.read<std::uint64_t>(9);
    ASSERT_EQ(std::uint8_t(b[chunk]), 0x06);
    const std::uint64_t claim = 2919304215ULL;
    std::memcpy(b.data() + chunk + 1 + 8 + 16, &claim, 8);
    const std::string msg = error_of([&] {
      McapReader reader(b, "claim");
      reader.read_messages({}, [](const McapChannel&, const McapMessage&) {});
    });
    EXPECT_NE(msg.find("2919304215"), std::string::npos) << msg;
    EXPECT_NE(msg.find("compressed bytes"), std::string::npos) << msg;  // rejected before allocating
  }
}
