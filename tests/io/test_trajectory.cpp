#include <gtest/gtest.h>

#include "sylva/core/error.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva_testing.hpp"

using namespace sylva;
using namespace sylva::io;
using sylva::testing::data;

using sylva::testing::error_of;

TEST(Trajectory, RealKittiGroundTruth) {
  SYLVA_REQUIRE_DATA("trajectories/KITTI_00_gt.txt");
  const Trajectory t = read_kitti_poses(data("trajectories/KITTI_00_gt.txt").string(),
                                        data("trajectories/KITTI_00_gt_times.txt").string());
  ASSERT_EQ(t.size(), 4541u);
  // Path length and last position computed independently (Python, from the raw columns).
  EXPECT_NEAR(path_length(t), 3724.1869905974436, 1e-6);
  EXPECT_NEAR(t.poses.back().translation().x(), -5.583931, 1e-9);
  EXPECT_NEAR(t.poses.back().translation().z(), 96.96153, 1e-9);
  EXPECT_DOUBLE_EQ(t.stamps[1], 1.037359e-01);
}

TEST(Trajectory, RealTumGroundTruthWithCommentsAndRepeatedStamp) {
  SYLVA_REQUIRE_DATA("trajectories/fr2_desk_groundtruth.txt");
  const Trajectory t = read_tum(data("trajectories/fr2_desk_groundtruth.txt").string());
  ASSERT_EQ(t.size(), 20957u);
  EXPECT_NEAR(path_length(t), 20.339009122208303, 1e-6);
  EXPECT_NEAR(t.stamps.back() - t.stamps.front(), 99.36450004577637, 1e-6);
}

TEST(Trajectory, TumAndKittiRoundTrip) {
  SYLVA_REQUIRE_DATA("trajectories/fr2_desk_ORB.txt");
  const Trajectory t = read_tum(data("trajectories/fr2_desk_ORB.txt").string());
  sylva::testing::TempDir dir;
  write_tum(dir.file("t.tum"), t);
  write_kitti_poses(dir.file("t.kitti"), t);
  const Trajectory a = read_tum(dir.file("t.tum"));
  const Trajectory b = read_kitti_poses(dir.file("t.kitti"));
  ASSERT_EQ(a.size(), t.size());
  ASSERT_EQ(b.size(), t.size());
  for (std::size_t i = 0; i < t.size(); i += 97) {
    EXPECT_NEAR(a.stamps[i], t.stamps[i], 1e-6);
    EXPECT_LT((a.poses[i].matrix() - t.poses[i].matrix()).cwiseAbs().maxCoeff(), 1e-7);
    EXPECT_LT((b.poses[i].matrix() - t.poses[i].matrix()).cwiseAbs().maxCoeff(), 1e-7);
  }
}

TEST(Trajectory, TruncatedCopiesOfRealFiles) {
  SYLVA_REQUIRE_DATA("trajectories/KITTI_00_gt.txt");
  sylva::testing::TempDir dir;
  // Cut in the middle of a line: the last line has too few values, named by line number.
  const std::string kitti = sylva::testing::truncated_copy(data("trajectories/KITTI_00_gt.txt"), 1000, dir, "gt.txt");
  EXPECT_NE(error_of([&] { read_kitti_poses(kitti); }).find("expected 12 (3x4 row-major) (" + kitti + ":"),
            std::string::npos);
  const std::string tum = sylva::testing::truncated_copy(data("trajectories/fr2_desk_ORB.txt"), 1000, dir, "orb.txt");
  EXPECT_NE(error_of([&] { read_tum(tum); }).find("expected 8"), std::string::npos);
}

TEST(Trajectory, BadInput) {
  EXPECT_EQ(error_of([] { parse_tum("1 2 3\n", "t.txt"); }),
            "TUM line has 3 values, expected 8 (t tx ty tz qx qy qz qw) (t.txt:1)");
  EXPECT_EQ(error_of([] { parse_tum("2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", "t.txt"); }),
            "timestamps go backwards at pose 2 (t.txt)");
  EXPECT_EQ(error_of([] { parse_tum("1 0 0 0 0 0 0 2\n", "t.txt"); }).substr(0, 15), "quaternion norm");
  EXPECT_EQ(error_of([] { parse_tum("# only a comment\n", "t.txt"); }), "trajectory holds no poses (t.txt)");
  EXPECT_EQ(error_of([] { parse_tum("1 0 0 x 0 0 0 1\n", "t.txt"); }),
            "expected a number for TUM pose, got 'x' (t.txt:1)");
  EXPECT_EQ(error_of([] { parse_kitti_poses("1 0 0 0 0 1 0 0 0 0 1\n", "p.txt"); }),
            "KITTI pose line has 11 values, expected 12 (3x4 row-major) (p.txt:1)");
  EXPECT_EQ(error_of([] { parse_kitti_poses("2 0 0 0 0 1 0 0 0 0 1 0\n", "p.txt"); }),
            "pose rotation is not a rotation matrix (p.txt:1)");
  SYLVA_REQUIRE_DATA("kitti00/poses.txt");
  sylva::testing::TempDir dir;
  sylva::testing::spit(dir.file("times.txt"), "0\n0.1\n");
  EXPECT_EQ(error_of([&] { read_kitti_poses(data("kitti00/poses.txt").string(), dir.file("times.txt")); }),
            "times file has 2 stamps for 6 poses (" + dir.file("times.txt") + ")");
}
