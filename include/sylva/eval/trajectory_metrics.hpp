#pragma once
// Trajectory metrics that reproduce evo (github.com/MichaelGrupp/evo) and the KITTI
// odometry devkit: association by stamp, Umeyama alignment, ATE/APE (translation part),
// evo-style RPE for a path delta, devkit-style RPE in percent.
// Convention: `ref` is the ground truth, `est` the estimate; poses are world <- body.
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "sylva/core/lie.hpp"
#include "sylva/io/trajectory.hpp"

namespace sylva::eval {

using IdPairs = std::vector<std::pair<std::size_t, std::size_t>>;

// Matched poses of two trajectories (same length, same order).
struct Associated {
  std::vector<SE3> ref, est;
  std::vector<double> stamps;  // the reference's
};

// evo sync.associate_trajectories: each stamp of the shorter trajectory takes the nearest
// stamp of the longer one if |dt| <= max_diff. With by_index the poses pair up by index
// (KITTI files without times); both must then have the same length.
Associated associate(const io::Trajectory& ref, const io::Trajectory& est, bool by_index = false,
                     double max_diff = 0.01);

// y ~ s R x + t (x: est positions, y: ref positions).
struct Similarity {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double s = 1.0;
};

enum class Alignment { None, SE3, Sim3 };
Alignment parse_alignment(std::string_view name);  // "none" | "se3" | "sim3"
std::string to_string(Alignment a);

// Umeyama (1991), least squares on positions, as evo geometry.umeyama_alignment.
// Throws sylva::Error on fewer than 3 points or a degenerate (e.g. collinear) set.
Similarity umeyama(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& y,
                   bool with_scale);

// Applies S to poses: rotation R * R_i, position s R p_i + t (evo align with scale).
std::vector<SE3> apply_similarity(const Similarity& S, const std::vector<SE3>& poses);

// The similarity that maps est onto ref (identity for Alignment::None).
Similarity align(const std::vector<SE3>& ref, const std::vector<SE3>& est, Alignment a);

// evo's statistics; std is the population std (numpy default).
struct ErrorStats {
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0, sse = 0;
  std::size_t count = 0;
};
ErrorStats error_stats(std::vector<double> errors);

// APE w.r.t. translation part: ||p_est,i - p_ref,i|| per pose.
std::vector<double> ape_translation(const std::vector<SE3>& ref, const std::vector<SE3>& est);

// Cumulative path length along the positions (0 at the first pose).
std::vector<double> accumulated_distances(const std::vector<SE3>& poses);

// evo filters.filter_pairs_by_path on `poses`. Consecutive mode: the path counter
// restarts at every pose where it first reaches delta; pairs join successive such poses
// (evo does not start at pose 0). all_pairs: for every i, the j whose path distance from
// i is closest to delta, kept if within tol.
// Which path: evo_rpe (metrics.RPE.process_data) filters on the *estimate*; the published
// KITTI 00 numbers reproduce only that way (353 ORB pairs; 356 on the reference).
IdPairs pairs_by_path(const std::vector<SE3>& poses, double delta, bool all_pairs = false, double tol = 0.0);

// RPE w.r.t. translation part: ||trans((Q_i^-1 Q_j)^-1 (P_i^-1 P_j))|| per pair
// (evo metrics.RPE; Q = ref, P = est).
std::vector<double> rpe_translation(const std::vector<SE3>& ref, const std::vector<SE3>& est,
                                    const IdPairs& pairs);

// evo_rpe-for-each (mode path): per bin, the mean RPE over all pairs (on the reference's
// path, as that tool does) of that length, tolerance bin * rel_tol. Empty bins are left out.
std::map<double, double> rpe_for_each(const std::vector<SE3>& ref, const std::vector<SE3>& est,
                                      const std::vector<double>& bins, double rel_tol = 0.1);

// KITTI devkit (evaluate_odometry.cpp calcSequenceErrors): every `step`-th first frame, each
// length, the first frame whose path distance exceeds it; error ||trans((P_i^-1 P_j)^-1
// (Q_i^-1 Q_j))|| / length. Percent per length and over all segments.
struct KittiRpe {
  double percent = 0;                     // mean over all segments, %
  std::map<double, double> by_length;     // mean per length, %; lengths with segments only
  std::size_t segments = 0;
};
inline const std::vector<double> kKittiRpeLengths = {1, 2, 5, 10, 20, 50, 100};
KittiRpe kitti_rpe(const std::vector<SE3>& ref, const std::vector<SE3>& est,
                   const std::vector<double>& lengths = kKittiRpeLengths, std::size_t step = 10);

struct MetricsOptions {
  Alignment align = Alignment::SE3;  // used for every metric, as evo_ape / evo_rpe -a [-s]
  double rpe_delta_m = 10.0;       // evo RPE pairs are taken on the (aligned) estimate
  bool all_pairs = false;
  double all_pairs_rel_tol = 0.1;  // only with all_pairs
  bool by_index = false;
  double max_diff_s = 0.01;
};

struct TrajectoryMetrics {
  ErrorStats ate;                // APE translation part after alignment, m
  double rpe_delta_m = 0;
  ErrorStats rpe;                // evo RPE translation part, m
  KittiRpe kitti;                // devkit RPE, %
  double path_length_m = 0;      // of the associated reference
  std::size_t associated_poses = 0;  // poses matched between reference and estimate
  Alignment aligned_with = Alignment::None;
  Similarity alignment;
};

TrajectoryMetrics evaluate(const io::Trajectory& ref, const io::Trajectory& est,
                           const MetricsOptions& opt = {});

// Keys: ate_rmse_m, ate {rmse, mean, median, std, min, max}, rpe_delta_m, rpe {...},
// rpe_percent, rpe_percent_by_length {"1": .., ...}, path_length_m, associated_poses, aligned_with.
nlohmann::json to_json(const TrajectoryMetrics& m);

// The report's "odometry" block (ARCHITECTURE.md): ATE after SE(3) alignment, RPE, path length.
// Throws sylva::Error where no SE(3) alignment exists (e.g. a path that has not moved yet).
nlohmann::json odometry_block(const io::Trajectory& gt, const io::Trajectory& est);

}  // namespace sylva::eval
