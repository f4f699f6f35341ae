// Trajectory metrics: Umeyama against a known transform, evo's published numbers on
// KITTI 00 (MichaelGrupp/evo test/data), errors, and the KITTI devkit RPE on a known drift.
#include <cmath>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sylva/eval/trajectory_metrics.hpp"
#include "sylva_testing.hpp"

namespace sylva::eval {
namespace {

using sylva::testing::data;
using sylva::testing::error_of;

const std::string kDir = "trajectories/";
const std::string kEvo = "trajectories/evo_results/";

nlohmann::json evo_stats(const std::string& name) {
  std::ifstream f(data(kEvo + name + "/stats.json"));
  return nlohmann::json::parse(f);
}

io::Trajectory kitti(const std::string& name) { return io::read_kitti_poses(data(kDir + name).string()); }

// |got - want| <= 1e-4 * |want|
void expect_rel(double got, double want, const char* what) {
  EXPECT_NEAR(got, want, 1e-4 * std::abs(want)) << what << ": got " << got << ", evo " << want;
}

io::Trajectory random_trajectory(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  io::Trajectory t;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    p += Eigen::Vector3d(g(rng), g(rng), 0.3 * g(rng));
    t.stamps.push_back(0.1 * static_cast<double>(i));
    t.poses.emplace_back(SO3::exp(0.5 * Eigen::Vector3d(g(rng), g(rng), g(rng))), p);
  }
  return t;
}

// est = S^-1 applied to ref, so aligning est onto ref must give back S.
void check_recovers(double scale, bool with_scale) {
  const io::Trajectory ref = random_trajectory(60, 7);
  Similarity S;
  S.R = SO3::exp(Eigen::Vector3d(0.3, -1.1, 2.0)).matrix();
  S.t = Eigen::Vector3d(4.0, -2.0, 7.5);
  S.s = scale;
  Similarity inv;
  inv.R = S.R.transpose();
  inv.s = 1.0 / S.s;
  inv.t = -inv.s * (inv.R * S.t);
  io::Trajectory est = ref;
  est.poses = apply_similarity(inv, ref.poses);

  std::vector<Eigen::Vector3d> x, y;
  for (std::size_t i = 0; i < ref.size(); ++i) x.push_back(est.poses[i].translation()), y.push_back(ref.poses[i].translation());
  const Similarity got = umeyama(x, y, with_scale);
  EXPECT_LT((got.R - S.R).norm(), 1e-9);
  EXPECT_LT((got.t - S.t).norm(), 1e-9);
  EXPECT_NEAR(got.s, S.s, 1e-9);

  MetricsOptions opt;
  opt.align = with_scale ? Alignment::Sim3 : Alignment::SE3;
  opt.rpe_delta_m = 5.0;
  const TrajectoryMetrics m = evaluate(ref, est, opt);
  EXPECT_EQ(m.associated_poses, ref.size());
  EXPECT_LT(m.ate.rmse, 1e-9);
  EXPECT_LT(m.ate.max, 1e-9);
  EXPECT_LT(m.rpe.max, 1e-9);  // aligned poses (rotation too) equal the reference
  EXPECT_LT(m.kitti.percent, 1e-9);
}

TEST(Umeyama, RecoversKnownSE3) { check_recovers(1.0, false); }
TEST(Umeyama, RecoversKnownSim3WithScale) { check_recovers(2.5, true); }

TEST(Umeyama, SE3AlignmentDoesNotFitScale) {
  // With scale 2.5 in the data, SE(3) alignment keeps s = 1 and leaves a residual.
  const io::Trajectory ref = random_trajectory(40, 3);
  Similarity half;
  half.s = 0.4;
  io::Trajectory est = ref;
  est.poses = apply_similarity(half, ref.poses);
  MetricsOptions opt;
  opt.align = Alignment::SE3;
  EXPECT_GT(evaluate(ref, est, opt).ate.rmse, 0.1);
  opt.align = Alignment::Sim3;
  const auto m = evaluate(ref, est, opt);
  EXPECT_LT(m.ate.rmse, 1e-9);
  EXPECT_NEAR(m.alignment.s, 2.5, 1e-9);
}

TEST(ErrorStats, MatchesNumpyDefinitions) {
  const ErrorStats s = error_stats({3.0, 1.0, 4.0, 2.0});
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // population std
  EXPECT_DOUBLE_EQ(s.sse, 30.0);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(error_stats({5.0, 1.0, 2.0}).median, 2.0);
}

// --- evo's published numbers (KITTI 00, evo test/data) -----------------------------

TEST(EvoKitti00, ApeSE3MatchesEvo) {
  SYLVA_REQUIRE_DATA(kDir + "KITTI_00_gt.txt");
  SYLVA_REQUIRE_DATA(kEvo + "orb_ape/stats.json");
  const auto gt = kitti("KITTI_00_gt.txt");
  MetricsOptions opt;
  opt.by_index = true;
  opt.align = Alignment::SE3;
  for (const std::string est : {"ORB", "SPTAM"}) {
    SCOPED_TRACE(est);
    const auto m = evaluate(gt, kitti("KITTI_00_" + est + ".txt"), opt);
    const auto evo = evo_stats(est == "ORB" ? "orb_ape" : "sptam_ape");
    EXPECT_EQ(m.associated_poses, 4541u);
    for (const char* k : {"rmse", "mean", "median", "std", "min", "max", "sse"}) {
      const ErrorStats& s = m.ate;
      const double got = std::string(k) == "rmse"     ? s.rmse
                         : std::string(k) == "mean"   ? s.mean
                         : std::string(k) == "median" ? s.median
                         : std::string(k) == "std"    ? s.std
                         : std::string(k) == "min"    ? s.min
                         : std::string(k) == "max"    ? s.max
                                                      : s.sse;
      expect_rel(got, evo.at(k).get<double>(), k);
    }
    if (est == "ORB") {
      expect_rel(m.ate.rmse, 1.30345, "rmse (literal)");
      expect_rel(m.ate.mean, 1.15700, "mean (literal)");
      expect_rel(m.ate.median, 1.06562, "median (literal)");
      expect_rel(m.ate.max, 3.58795, "max (literal)");
    } else {
      expect_rel(m.ate.rmse, 3.73849, "rmse (literal)");
    }
  }
}

TEST(EvoKitti00, Rpe10mConsecutiveUnalignedMatchesEvo) {
  SYLVA_REQUIRE_DATA(kDir + "KITTI_00_gt.txt");
  SYLVA_REQUIRE_DATA(kEvo + "orb_rpe/stats.json");
  const auto gt = kitti("KITTI_00_gt.txt");
  for (const std::string est : {"ORB", "SPTAM"}) {
    SCOPED_TRACE(est);
    const auto e = kitti("KITTI_00_" + est + ".txt");
    // evo takes the pairs on the estimate's path (353 for ORB; the reference gives 356).
    const auto pairs = pairs_by_path(e.poses, 10.0);
    EXPECT_EQ(pairs.size(), est == "ORB" ? 353u : 355u);
    const ErrorStats s = error_stats(rpe_translation(gt.poses, e.poses, pairs));
    const auto evo = evo_stats(est == "ORB" ? "orb_rpe" : "sptam_rpe");
    // evo's sse / rmse^2 is its number of pairs.
    const double evo_n = evo.at("sse").get<double>() / std::pow(evo.at("rmse").get<double>(), 2);
    EXPECT_EQ(static_cast<double>(s.count), std::round(evo_n));
    expect_rel(s.rmse, evo.at("rmse").get<double>(), "rmse");
    expect_rel(s.mean, evo.at("mean").get<double>(), "mean");
    expect_rel(s.median, evo.at("median").get<double>(), "median");
    expect_rel(s.std, evo.at("std").get<double>(), "std");
    expect_rel(s.min, evo.at("min").get<double>(), "min");
    expect_rel(s.max, evo.at("max").get<double>(), "max");
    expect_rel(s.sse, evo.at("sse").get<double>(), "sse");
    expect_rel(s.rmse, est == "ORB" ? 0.22626 : 0.27607, "rmse (literal)");
    if (est == "ORB") expect_rel(s.mean, 0.16902, "mean (literal)");

    // Through evaluate(): SE(3) alignment leaves the RPE unchanged.
    MetricsOptions opt;
    opt.by_index = true;
    const auto m = evaluate(gt, e, opt);
    expect_rel(m.rpe.rmse, evo.at("rmse").get<double>(), "rmse via evaluate (SE(3) aligned)");
  }
}

// evo's orb_rpe-for-each / sptam_rpe-for-each were computed on evo's ROS_example.bag
// (ref "groundtruth", est "ORB-SLAM" / "S-PTAM" topics: see their info.json), which is not
// in the shared data; their values (~0.11 m per metre) do not come from these KITTI files.
// So only check that the sub-sequence means are consistent with the 10 m RPE above.
TEST(EvoKitti00, RpeForEachIsConsistentWithRpe) {
  SYLVA_REQUIRE_DATA(kDir + "KITTI_00_gt.txt");
  SYLVA_REQUIRE_DATA(kEvo + "orb_rpe/stats.json");
  const auto gt = kitti("KITTI_00_gt.txt");
  const auto e = kitti("KITTI_00_ORB.txt");
  const auto r = rpe_for_each(gt.poses, e.poses, {10, 20, 30, 40, 50});
  ASSERT_EQ(r.size(), 5u);
  EXPECT_NEAR(r.at(10), evo_stats("orb_rpe").at("mean").get<double>(), 0.02);
  for (double bin : {20.0, 30.0, 40.0, 50.0}) EXPECT_GT(r.at(bin), r.at(bin - 10)) << bin;
}

// TUM fr2/desk: association by stamp (max_diff 0.01 s) of 2893 ORB poses into 20957.
TEST(TumFr2Desk, AssociatesByStampAndAlignsSim3) {
  SYLVA_REQUIRE_DATA(kDir + "fr2_desk_groundtruth.txt");
  const auto gt = io::read_tum(data(kDir + "fr2_desk_groundtruth.txt").string());
  const auto orb = io::read_tum(data(kDir + "fr2_desk_ORB.txt").string());
  MetricsOptions opt;
  opt.align = Alignment::Sim3;
  opt.rpe_delta_m = 1.0;
  const auto m = evaluate(gt, orb, opt);
  EXPECT_EQ(m.associated_poses, 2174u);  // evo's argmin association, checked by brute force
  EXPECT_LT(m.ate.rmse, 0.02);
  EXPECT_NEAR(m.alignment.s, 1.0, 0.05);
  EXPECT_GT(m.rpe.count, 10u);
}

// --- errors -----------------------------------------------------------------------

TEST(TrajectoryMetricsErrors, NoCommonStampsIsAnError) {
  io::Trajectory a = random_trajectory(10, 1), b = random_trajectory(10, 2);
  for (auto& t : b.stamps) t += 1000.0;
  const std::string msg = error_of([&] { associate(a, b); });
  EXPECT_NE(msg.find("cannot be associated"), std::string::npos) << msg;
  EXPECT_NE(msg.find("0.01 s"), std::string::npos) << msg;
  EXPECT_NE(error_of([&] { evaluate(a, b); }), "no error");
}

TEST(TrajectoryMetricsErrors, ByIndexNeedsEqualLengths) {
  const io::Trajectory a = random_trajectory(10, 1), b = random_trajectory(9, 2);
  const std::string msg = error_of([&] { associate(a, b, true); });
  EXPECT_NE(msg.find("by index"), std::string::npos) << msg;
}

TEST(TrajectoryMetricsErrors, FewerThanThreePosesCannotBeAligned) {
  const io::Trajectory a = random_trajectory(2, 1);
  const std::string msg = error_of([&] { evaluate(a, a); });
  EXPECT_NE(msg.find("at least 3 poses"), std::string::npos) << msg;
  MetricsOptions none;
  none.align = Alignment::None;
  EXPECT_EQ(error_of([&] { evaluate(a, a, none); }), "no error");
}

TEST(TrajectoryMetricsErrors, CollinearPositionsCannotBeAligned) {
  io::Trajectory a;
  for (int i = 0; i < 5; ++i) a.stamps.push_back(i), a.poses.emplace_back(SO3(), Eigen::Vector3d(i, 0, 0));
  EXPECT_NE(error_of([&] { evaluate(a, a); }).find("degenerate"), std::string::npos);
}

TEST(TrajectoryMetricsErrors, UnknownAlignmentName) {
  EXPECT_EQ(parse_alignment("sim3"), Alignment::Sim3);
  EXPECT_NE(error_of([] { parse_alignment("affine"); }).find("unknown alignment"), std::string::npos);
}

TEST(TrajectoryMetrics, AssociatesByNearestStampWithinMaxDiff) {
  io::Trajectory ref = random_trajectory(20, 1);  // stamps 0, 0.1, ...
  io::Trajectory est;
  for (std::size_t i = 0; i < ref.size(); i += 2) {  // every 2nd, 5 ms late; one 50 ms late
    est.stamps.push_back(ref.stamps[i] + (i == 10 ? 0.05 : 0.005));
    est.poses.push_back(ref.poses[i]);
  }
  const Associated a = associate(ref, est);
  ASSERT_EQ(a.ref.size(), 9u);
  for (std::size_t k = 0; k < a.ref.size(); ++k)
    EXPECT_EQ(a.ref[k].translation(), a.est[k].translation());
}

// A straight line, 0.25 m per frame (exact in binary); the estimate travels 2% too far.
void drifting_line(std::size_t n, io::Trajectory& ref, io::Trajectory& est) {
  ref = {}, est = {};
  for (std::size_t i = 0; i < n; ++i) {
    const double x = 0.25 * static_cast<double>(i);
    ref.stamps.push_back(static_cast<double>(i));
    ref.poses.emplace_back(SO3(), Eigen::Vector3d(x, 0, 0));
    est.poses.emplace_back(SO3(), Eigen::Vector3d(1.02 * x, 0, 0));
  }
  est.stamps = ref.stamps;
}

TEST(EvoRpe, PairSelectionAndErrorOnKnownDrift) {
  io::Trajectory ref, est;
  drifting_line(1001, ref, est);  // 250 m
  // Consecutive: ids where the path first reaches 10 m (frames 40, 80, ..., 1000).
  const IdPairs pairs = pairs_by_path(ref.poses, 10.0);
  ASSERT_EQ(pairs.size(), 24u);
  EXPECT_EQ(pairs.front(), std::make_pair(std::size_t{40}, std::size_t{80}));
  const ErrorStats s = error_stats(rpe_translation(ref.poses, est.poses, pairs));
  EXPECT_NEAR(s.mean, 0.2, 1e-9);
  EXPECT_NEAR(s.std, 0.0, 1e-9);
  // all_pairs: every i with 10 m of path left, j = i + 40.
  const IdPairs all = pairs_by_path(ref.poses, 10.0, true, 0.1);
  ASSERT_EQ(all.size(), 961u);
  for (const auto& [i, j] : all) EXPECT_EQ(j, i + 40);
  const auto each = rpe_for_each(ref.poses, est.poses, {10, 20, 300}, 0.01);
  EXPECT_NEAR(each.at(10), 0.2, 1e-9);
  EXPECT_NEAR(each.at(20), 0.4, 1e-9);
  EXPECT_EQ(each.count(300), 0u);  // longer than the path
}

// --- KITTI devkit RPE on a known drift ----------------------------------------------

TEST(KittiRpe, ConstantScaleDriftGivesAnalyticPercent) {
  // The devkit segment ends at the first frame beyond `len`, i.e. at len + 0.25 m, so
  // the error is 0.02 * (len + 0.25) / len.
  io::Trajectory ref, est;
  drifting_line(1001, ref, est);  // 250 m
  const KittiRpe r = kitti_rpe(ref.poses, est.poses);
  double sum = 0;
  std::size_t count = 0;
  for (double len : kKittiRpeLengths) {
    // first frames f = 0, 10, ... with 0.25 f + len < 250
    const auto segs = static_cast<std::size_t>(std::ceil((1000.0 - 4.0 * len) / 10.0));
    const double pct = 2.0 * (len + 0.25) / len;
    ASSERT_EQ(r.by_length.count(len), 1u) << len;
    EXPECT_NEAR(r.by_length.at(len), pct, 1e-9) << len;
    sum += pct * static_cast<double>(segs);
    count += segs;
  }
  EXPECT_EQ(r.segments, count);
  EXPECT_NEAR(r.percent, sum / static_cast<double>(count), 1e-9);

  // A 60 m path: the 100 m length has no segment and is left out.
  ref.poses.resize(241), est.poses.resize(241);
  const KittiRpe shorter = kitti_rpe(ref.poses, est.poses);
  EXPECT_EQ(shorter.by_length.count(100.0), 0u);
  EXPECT_EQ(shorter.by_length.count(50.0), 1u);

  // Through evaluate() and the JSON keys.
  ref.stamps.resize(241), est.stamps.resize(241);
  MetricsOptions opt;
  opt.align = Alignment::None;
  const auto j = to_json(evaluate(ref, est, opt));
  EXPECT_NEAR(j.at("rpe_percent_by_length").at("10").get<double>(), 2.0 * 10.25 / 10.0, 1e-9);
  EXPECT_FALSE(j.at("rpe_percent_by_length").contains("100"));
  EXPECT_NEAR(j.at("path_length_m").get<double>(), 60.0, 1e-12);
  EXPECT_EQ(j.at("aligned_with"), "none");
  EXPECT_EQ(j.at("associated_poses"), 241);
  for (const char* k : {"ate_rmse_m", "ate", "rpe_delta_m", "rpe", "rpe_percent"}) EXPECT_TRUE(j.contains(k)) << k;
}

}  // namespace
}  // namespace sylva::eval
