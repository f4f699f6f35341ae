#include "sylva/viz/trajectory_error.hpp"

#include "sylva/core/error.hpp"
#include "sylva/eval/trajectory_metrics.hpp"

namespace sylva::viz {

std::optional<AlignedTruth> align_truth(const io::Trajectory& gt, const io::Trajectory& est) {
  if (gt.empty() || est.empty()) return std::nullopt;
  const eval::Associated a = eval::associate(gt, est);
  if (a.ref.empty()) return std::nullopt;
  AlignedTruth out;
  eval::Similarity S;  // est -> truth
  try {
    S = eval::align(a.ref, a.est, eval::Alignment::SE3);
    out.se3_aligned = true;
  } catch (const Error&) {
    const SE3 T = a.ref.front() * a.est.front().inverse();
    S.R = T.rotation(), S.t = T.translation();
  }
  eval::Similarity inv;
  inv.R = S.R.transpose(), inv.t = -(S.R.transpose() * S.t);
  out.truth_to_estimate = SE3(SO3::from_matrix(inv.R), inv.t);
  out.truth_to_estimate_at_start = a.est.front() * a.ref.front().inverse();
  out.truth.stamps = a.stamps;
  out.truth.poses = eval::apply_similarity(inv, a.ref);
  out.error_m = eval::ape_translation(a.ref, eval::apply_similarity(S, a.est));
  out.distance_m = eval::accumulated_distances(a.ref);
  return out;
}

}  // namespace sylva::viz
