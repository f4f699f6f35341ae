// A simulated sylva sequence converted to an MCAP bag holds the same scans, IMU and
// extrinsics bit for bit, and `sylva odometry bag.mcap` gives the trajectory of
// `sylva odometry D` (issue 10 acceptance; `sylva run` does not exist yet).
#include <sys/wait.h>

#include <gtest/gtest.h>

#include "sylva/io/sequence.hpp"
#include "sylva/ros/bag.hpp"
#include "sylva/ros/messages.hpp"
#include "sylva/ros/sequence_bag.hpp"
#include "sylva_testing.hpp"

using namespace sylva;
using sylva::testing::slurp;
using sylva::testing::TempDir;

namespace {

int sylva_cmd(const std::string& args) {
  const std::string cmd = std::string(SYLVA_BINARY) + " --quiet " + args + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class SequenceBag : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    ASSERT_EQ(sylva_cmd("simulate --preset ugv-trail --frames 25 --seed 5 --out " + seq()), 0);
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string seq() { return dir_->file("D"); }
  static TempDir* dir_;
};
TempDir* SequenceBag::dir_ = nullptr;

}  // namespace

TEST_F(SequenceBag, ScansImuAndExtrinsicsSurviveExactly) {
  for (const auto time : {ros::TimeField::OusterNs, ros::TimeField::FloatSeconds}) {
    const std::string bag = dir_->file("bag.mcap");
    const auto s = ros::write_sequence_bag(seq(), bag, time);
    const io::SequenceMeta meta = io::read_sequence_meta(seq());
    ASSERT_EQ(s.scans, std::size_t(meta.frames));
    const ros::BagFrames f = ros::read_bag_frames(bag);
    EXPECT_EQ(f.lidar_topic, ros::kLidarTopic);
    EXPECT_EQ(f.imu_topic, ros::kImuTopic);
    EXPECT_TRUE(f.notes.empty());
    EXPECT_EQ(f.base_frame, ros::kBaseFrame);
    const SE3 Tl = io::from_pose_array(meta.lidar.T_base_lidar), Ti = io::from_pose_array(meta.imu.T_base_imu);
    EXPECT_EQ(f.T_base_lidar.matrix(), Tl.matrix());
    EXPECT_EQ(f.T_base_imu.matrix(), Ti.matrix());
    const auto imu = io::read_imu_csv(seq() + "/imu.csv");
    ASSERT_EQ(f.imu.size(), imu.size());
    for (std::size_t k = 0; k < imu.size(); ++k) {
      ASSERT_EQ(f.imu[k].t, imu[k].t) << k;
      ASSERT_EQ(f.imu[k].acc, imu[k].acc) << k;
      ASSERT_EQ(f.imu[k].gyro, imu[k].gyro) << k;
    }
    ASSERT_EQ(f.scan_messages.size(), std::size_t(meta.frames));
    for (int k = 0; k < meta.frames; ++k) {
      const PointCloud a = io::read_sequence_scan(seq(), k).cloud, b = ros::decode_scan(f, std::size_t(k));
      ASSERT_EQ(a.stamp, b.stamp) << k;
      ASSERT_EQ(a.size(), b.size()) << k;
      EXPECT_TRUE(a.xyz == b.xyz) << k;
      EXPECT_TRUE(a.time == b.time) << k;
      EXPECT_TRUE(a.intensity == b.intensity) << k;
      EXPECT_TRUE(a.ring == b.ring) << k;
      EXPECT_TRUE(a.label == b.label) << k;
    }
  }
}

TEST_F(SequenceBag, OdometryOnTheBagEqualsOdometryOnTheSequence) {
  const std::string bag = dir_->file("cli.mcap");
  ASSERT_EQ(sylva_cmd("convert " + seq() + " " + bag), 0);
  ASSERT_EQ(sylva_cmd("odometry " + seq() + " --out " + dir_->file("O1")), 0);
  ASSERT_EQ(sylva_cmd("odometry " + bag + " --out " + dir_->file("O2") + " --mcap " + dir_->file("res.mcap")), 0);
  const std::string a = slurp(dir_->file("O1/trajectory.tum")), b = slurp(dir_->file("O2/trajectory.tum"));
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  // The result bag: one Odometry and one /tf per frame, one Path with every pose.
  const auto res = ros::open_bag(dir_->file("res.mcap"));
  ASSERT_NE(res->topic("/sylva/odometry"), nullptr);
  EXPECT_EQ(res->topic("/sylva/odometry")->message_count, 25u);
  EXPECT_EQ(res->topic("/tf")->message_count, 25u);
  std::size_t poses = 0;
  res->read({"/sylva/path"}, [&](const ros::BagMessage& m) { poses = ros::decode<ros::Path>(m.data, "").poses.size(); });
  EXPECT_EQ(poses, 25u);
  // Issue 24: the registration's covariance in each Odometry after the first scan: symmetric,
  // positive variances (metres and radians squared, far below 1 in a forest).
  std::size_t with_covariance = 0;
  res->read({"/sylva/odometry"}, [&](const ros::BagMessage& m) {
    const auto o = ros::decode<ros::Odometry>(m.data, "");
    if (o.pose_covariance[0] == 0.0) return;
    ++with_covariance;
    for (int i = 0; i < 6; ++i) {
      EXPECT_GT(o.pose_covariance[i * 7], 0.0);
      EXPECT_LT(o.pose_covariance[i * 7], 1.0);
      for (int j = 0; j < 6; ++j) EXPECT_DOUBLE_EQ(o.pose_covariance[i * 6 + j], o.pose_covariance[j * 6 + i]);
    }
  });
  EXPECT_GE(with_covariance, 23u);
  // Topic options: a wrong name is an error naming the topic; a non-bag input rejects them.
  EXPECT_EQ(sylva_cmd("odometry " + bag + " --out " + dir_->file("O3") + " --lidar-topic /nope"), 1);
  EXPECT_EQ(sylva_cmd("odometry " + seq() + " --out " + dir_->file("O3") + " --imu-topic /imu"), 1);
}
