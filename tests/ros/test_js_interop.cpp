// Independent check (issue 10): the reference MCAP / ROS 2 CDR libraries from npm
// (@mcap/core, @mcap/support, @foxglove/rosmsg2-serialization; installed by the CTest
// fixture ros_js_setup into <build>/ros-js) (a) write a bag with full message definitions
// that sylva must read correctly, and (b) read and decode bags that sylva wrote.
#include <sys/wait.h>

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sylva/ros/bag.hpp"
#include "sylva/ros/mcap.hpp"
#include "sylva/ros/messages.hpp"
#include "sylva/ros/pointcloud2.hpp"
#include "sylva/ros/result_bag.hpp"
#include "sylva/ros/sequence_bag.hpp"
#include "sylva_testing.hpp"

using namespace sylva;
using nlohmann::json;
using sylva::testing::TempDir;

namespace {

const std::filesystem::path kJs = SYLVA_ROS_JS_DIR;

#define REQUIRE_NODE_MODULES()                                                                           \
  do {                                                                                                   \
    if (!std::filesystem::exists(kJs / "node_modules/@mcap/core") || std::system("node --version >/dev/null 2>&1") != 0) \
      GTEST_SKIP() << "npm packages not installed in " << kJs << " (npm/node unavailable; see ros_js_setup)"; \
  } while (0)

json node(const std::string& args, const TempDir& dir) {
  const std::string out = dir.file("node.json"), err = dir.file("node.err");
  const std::string cmd = "cd '" + kJs.string() + "' && node check.mjs " + args + " >'" + out + "' 2>'" + err + "'";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd << "\n" << sylva::testing::slurp(err);
  return json::parse(sylva::testing::slurp(out));
}

}  // namespace

TEST(JsInterop, SylvaReadsABagTheReferenceLibrariesWrote) {
  REQUIRE_NODE_MODULES();
  TempDir dir;
  const std::string bag = dir.file("js.mcap");
  const auto real = sylva::testing::data("rosbag2/nav2_turtlebot.mcap");
  const json expected = node("write '" + bag + "'" + (std::filesystem::exists(real) ? " '" + real.string() + "'" : ""), dir);

  const auto b = ros::open_bag(bag);
  EXPECT_EQ(b->topic("/points")->type, "sensor_msgs/msg/PointCloud2");
  EXPECT_EQ(b->topic("/points")->message_count, 3u);
  EXPECT_EQ(b->topic("/imu")->message_count, 30u);
  EXPECT_EQ(b->storage()["index"], "summary");
  const ros::BagFrames f = ros::read_bag_frames(bag);
  EXPECT_EQ(f.lidar_topic, "/points");
  EXPECT_EQ(f.imu_topic, "/imu");
  EXPECT_EQ(f.base_frame, "base_link");
  EXPECT_TRUE(f.notes.empty());
  EXPECT_TRUE(f.T_base_lidar.translation().isApprox(Eigen::Vector3d(0.1, -0.2, 0.5)));
  EXPECT_NEAR((f.T_base_lidar.so3().matrix() * Eigen::Vector3d::UnitX()).y(), 1.0, 1e-12);  // yaw 90 deg
  EXPECT_TRUE(f.T_base_imu.translation().isApprox(Eigen::Vector3d(0, 0, 0.3)));

  ASSERT_EQ(f.scan_messages.size(), expected["scans"].size());
  for (std::size_t k = 0; k < f.scan_messages.size(); ++k) {
    const json& e = expected["scans"][k];
    const PointCloud c = ros::decode_scan(f, k);
    EXPECT_EQ(c.size(), e["points"].get<std::size_t>());
    EXPECT_EQ(ros::to_nanoseconds(ros::from_seconds(c.stamp)), std::stoll(e["stamp_ns"].get<std::string>()));
    ASSERT_NE(c.extra("reflectivity"), nullptr);
    for (const json& s : e["samples"]) {
      const std::size_t i = s["i"];
      EXPECT_EQ(c.xyz[i].x(), s["x"].get<double>());
      EXPECT_EQ(c.xyz[i].z(), s["z"].get<double>());
      EXPECT_EQ(c.time[i], float(s["t_ns"].get<double>() * 1e-9));
      EXPECT_EQ(c.ring[i], s["ring"].get<int>());
      EXPECT_EQ(c.extra("reflectivity")->values[i], 7.0);
    }
  }
  ASSERT_EQ(f.imu.size(), 30u);
  for (std::size_t k = 0; k < 30; ++k) {
    const json& e = expected["imu"][k];
    EXPECT_EQ(f.imu[k].acc.x(), e["acc"]["x"].get<double>());
    EXPECT_EQ(f.imu[k].gyro.y(), e["gyro"]["y"].get<double>());
  }
  std::size_t odom = 0;
  b->read({"/odom"}, [&](const ros::BagMessage& m) {
    const auto o = ros::decode<ros::Odometry>(m.data, "/odom");
    EXPECT_EQ(o.child_frame_id, "base_footprint");
    EXPECT_EQ(o.pose.position.y, 2.0 * double(odom));
    ++odom;
  });
  EXPECT_EQ(odom, expected["odom"].get<std::size_t>());
}

TEST(JsInterop, TheReferenceLibrariesDecodeWhatSylvaWrote) {
  REQUIRE_NODE_MODULES();
  TempDir dir;
  // Results: poses, a traversability cloud and a 2-layer 3 x 4 grid.
  const std::string res = dir.file("res.mcap");
  {
    ros::ResultBag bag(res);
    for (int k = 0; k < 10; ++k)
      bag.add_pose(100.0 + 0.1 * k, SE3(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitZ())),
                                        Eigen::Vector3d(k, 0.5 * k, 0)));
    PointCloud c;
    c.stamp = 100.5;
    c.xyz = {{1.5, -2.25, 0.125}, {3, 4, 5}};
    c.intensity = {10, 20};
    c.add_extra("traversability").values = {0.8, 0.0};
    bag.add_traversability_cloud(c, "odom");
    ros::GridLayers g;
    g.stamp = 100.9;
    g.rows = 3;
    g.cols = 4;
    g.resolution = 0.5;
    g.origin_x = -1;
    g.origin_y = 2;
    g.names = {"elevation", "traversability"};
    g.layers = {std::vector<float>(12), std::vector<float>(12, 1.0f)};
    for (int i = 0; i < 12; ++i) g.layers[0][i] = float(i);  // row-major: value = r * 4 + c
    bag.add_grid(g);
    bag.close();
  }
  const json d = node("read '" + res + "'", dir);
  EXPECT_EQ(d["topics"]["/sylva/odometry"]["type"], "nav_msgs/msg/Odometry");
  EXPECT_EQ(d["topics"]["/sylva/odometry"]["count"], 10);
  EXPECT_EQ(d["messages"]["/sylva/odometry"]["read"], 10);
  EXPECT_EQ(d["messages"]["/tf"]["read"], 10);
  const json& odom = d["messages"]["/sylva/odometry"]["last"];
  EXPECT_EQ(odom["child_frame_id"], "base_link");
  EXPECT_EQ(odom["pose"]["pose"]["position"]["x"], 9.0);
  EXPECT_NEAR(odom["pose"]["pose"]["orientation"]["z"].get<double>(), std::sin(0.45), 1e-12);
  EXPECT_EQ(odom["header"]["stamp"]["sec"], 100);
  EXPECT_EQ(odom["header"]["stamp"]["nanosec"], 900000000);
  EXPECT_EQ(d["messages"]["/sylva/path"]["first"]["poses"], 10);
  const json& cloud = d["messages"]["/sylva/traversability"]["first"];
  EXPECT_EQ(cloud["width"], 2);
  EXPECT_EQ(cloud["fields"], json({"x", "y", "z", "intensity", "traversability"}));
  EXPECT_EQ(cloud["first_point"]["x"], 1.5);
  EXPECT_EQ(cloud["first_point"]["y"], -2.25);
  EXPECT_NEAR(cloud["first_point"]["traversability"].get<double>(), 0.8, 1e-7);
  const json& grid = d["messages"]["/sylva/grid"]["first"];
  EXPECT_EQ(grid["layers"], json({"elevation", "traversability"}));
  EXPECT_EQ(grid["info"]["length_x"], 2.0);
  EXPECT_EQ(grid["info"]["length_y"], 1.5);
  EXPECT_EQ(grid["info"]["pose"]["position"]["x"], 0.0);
  EXPECT_EQ(grid["info"]["pose"]["position"]["y"], 2.75);
  EXPECT_EQ(grid["data"][0]["dim"][0]["label"], "column_index");
  // grid_map (0, 0) is the max-x, max-y cell: sylva (r = 2, c = 3) = 11; the next value in
  // column-major order is i = 1 (x decreasing): sylva (2, 2) = 10.
  EXPECT_EQ(grid["data"][0]["values"][0], 11.0);
  EXPECT_EQ(grid["data"][0]["values"][1], 10.0);
  EXPECT_EQ(grid["data"][0]["values"][4], 7.0);  // j = 1: y decreasing, sylva (1, 3)

  // Sensors: a bag converted from a tiny hand-made sequence of messages.
  const std::string sensors = dir.file("sensors.mcap");
  {
    ros::McapWriter w(sensors, {ros::McapCompression::Lz4});
    const auto pc = w.add_ros2_topic("/points", ros::PointCloud2::type);
    const auto imu = w.add_ros2_topic("/imu", ros::Imu::type);
    const auto info = w.add_ros2_topic("/camera/info", ros::CameraInfo::type);
    const auto img = w.add_ros2_topic("/camera/image", ros::Image::type);
    const auto jpg = w.add_ros2_topic("/camera/compressed", ros::CompressedImage::type);
    PointCloud c;
    c.stamp = 7.25;
    c.xyz = {{1, 2, 3}};
    c.time = {0.0625f};  // exact in float: 62500000 ns
    c.ring = {9};
    w.write(pc, 7250000000, ros::encode(ros::to_point_cloud2(c, "lidar")));
    ros::Imu m;
    m.header.stamp = {7, 5};
    m.linear_acceleration.z = 9.81;
    w.write(imu, 7000000005, ros::encode(m));
    ros::CameraInfo ci;
    ci.width = 640;
    ci.distortion_model = "plumb_bob";
    ci.d = {0.1, -0.2, 0, 0, 0};
    ci.k = {500, 0, 320, 0, 500, 240, 0, 0, 1};
    w.write(info, 7000000000, ros::encode(ci));
    ros::Image im;
    im.width = 2;
    im.height = 1;
    im.encoding = "rgb8";
    im.step = 6;
    im.data = "abcdef";
    w.write(img, 7000000000, ros::encode(im));
    ros::CompressedImage ji;
    ji.format = "jpeg";
    ji.data = "\xff\xd8";
    w.write(jpg, 7000000000, ros::encode(ji));
    w.close();
  }
  const json s = node("read '" + sensors + "'", dir);
  const json& p = s["messages"]["/points"]["first"];
  EXPECT_EQ(p["fields"], json({"x", "y", "z", "t", "ring"}));
  EXPECT_EQ(p["first_point"]["t"], 62500000);
  EXPECT_EQ(p["first_point"]["ring"], 9);
  EXPECT_EQ(p["header"]["stamp"]["nanosec"], 250000000);
  EXPECT_EQ(s["messages"]["/imu"]["first"]["linear_acceleration"]["z"], 9.81);
  EXPECT_EQ(s["messages"]["/imu"]["first"]["header"]["stamp"]["nanosec"], 5);
  EXPECT_EQ(s["messages"]["/camera/info"]["first"]["k"][2], 320.0);
  EXPECT_EQ(s["messages"]["/camera/info"]["first"]["d"][1], -0.2);
  EXPECT_EQ(s["messages"]["/camera/image"]["first"]["encoding"], "rgb8");
  EXPECT_EQ(s["messages"]["/camera/image"]["first"]["data"], 6);
  EXPECT_EQ(s["messages"]["/camera/compressed"]["first"]["format"], "jpeg");
  EXPECT_EQ(s["messages"]["/camera/compressed"]["first"]["data"], 2);
}
