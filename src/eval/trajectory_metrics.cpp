#include "sylva/eval/trajectory_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <numeric>

#include <Eigen/SVD>

#include "sylva/core/error.hpp"

namespace sylva::eval {
namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void check_same_size(const std::vector<SE3>& ref, const std::vector<SE3>& est) {
  if (ref.size() != est.size())
    throw Error("reference and estimate differ in length: " + std::to_string(ref.size()) + " vs " +
                std::to_string(est.size()) + " poses (associate them first)");
}

// Indices of the nearest stamp in `sorted` for each query, if within max_diff
// (evo sync.matching_time_indices; ties take the first, as np.argmin).
std::vector<std::pair<std::size_t, std::size_t>> match_stamps(const std::vector<double>& query,
                                                              const std::vector<double>& sorted,
                                                              double max_diff) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < query.size(); ++i) {
    const auto it = std::lower_bound(sorted.begin(), sorted.end(), query[i]);
    std::size_t best = sorted.size();
    double best_d = std::numeric_limits<double>::infinity();
    // The nearest is at it or just before; stamps may repeat, so take the first of a run.
    for (auto c : {it, it == sorted.begin() ? it : std::prev(it)}) {
      if (c == sorted.end()) continue;
      auto first = std::lower_bound(sorted.begin(), sorted.end(), *c);
      const double d = std::abs(*first - query[i]);
      const auto k = static_cast<std::size_t>(first - sorted.begin());
      if (d < best_d || (d == best_d && k < best)) best_d = d, best = k;
    }
    if (best < sorted.size() && best_d <= max_diff) out.emplace_back(i, best);
  }
  return out;
}

}  // namespace

Associated associate(const io::Trajectory& ref, const io::Trajectory& est, bool by_index, double max_diff) {
  if (ref.empty() || est.empty()) throw Error("cannot associate an empty trajectory");
  Associated a;
  if (by_index) {
    if (ref.size() != est.size())
      throw Error("cannot associate by index: reference has " + std::to_string(ref.size()) + " poses, estimate " +
                  std::to_string(est.size()));
    a.ref = ref.poses;
    a.est = est.poses;
    a.stamps = ref.stamps;
    return a;
  }
  if (ref.stamps.size() != ref.size() || est.stamps.size() != est.size())
    throw Error("trajectory stamps and poses differ in count");
  if (!std::is_sorted(ref.stamps.begin(), ref.stamps.end()) || !std::is_sorted(est.stamps.begin(), est.stamps.end()))
    throw Error("cannot associate: trajectory stamps are not sorted");
  // evo matches each stamp of the shorter trajectory into the longer one.
  const bool est_longer = est.size() > ref.size();
  const io::Trajectory& shorter = est_longer ? ref : est;
  const io::Trajectory& longer = est_longer ? est : ref;
  const auto m = match_stamps(shorter.stamps, longer.stamps, max_diff);
  if (m.empty())
    throw Error("trajectories cannot be associated: no stamps match within " + num(max_diff) +
                " s (reference " + num(ref.stamps.front()) + ".." + num(ref.stamps.back()) + " s, estimate " +
                num(est.stamps.front()) + ".." + num(est.stamps.back()) + " s)");
  for (const auto& [is, il] : m) {
    const std::size_t ir = est_longer ? is : il, ie = est_longer ? il : is;
    a.ref.push_back(ref.poses[ir]);
    a.est.push_back(est.poses[ie]);
    a.stamps.push_back(ref.stamps[ir]);
  }
  return a;
}

Alignment parse_alignment(std::string_view name) {
  if (name == "none") return Alignment::None;
  if (name == "se3") return Alignment::SE3;
  if (name == "sim3") return Alignment::Sim3;
  throw Error("unknown alignment '" + std::string(name) + "' (expected none, se3 or sim3)");
}

std::string to_string(Alignment a) {
  switch (a) {
    case Alignment::None: return "none";
    case Alignment::SE3: return "se3";
    case Alignment::Sim3: return "sim3";
  }
  return "none";
}

Similarity umeyama(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& y, bool with_scale) {
  if (x.size() != y.size())
    throw Error("Umeyama alignment needs as many source as target points (" + std::to_string(x.size()) + " vs " +
                std::to_string(y.size()) + ")");
  if (x.size() < 3)
    throw Error("Umeyama alignment needs at least 3 poses, got " + std::to_string(x.size()));
  const double n = static_cast<double>(x.size());
  Eigen::Vector3d mx = Eigen::Vector3d::Zero(), my = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= n;
  my /= n;
  double sigma_x = 0;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < x.size(); ++i) {
    sigma_x += (x[i] - mx).squaredNorm();
    cov += (y[i] - my) * (x[i] - mx).transpose();
  }
  sigma_x /= n;
  cov /= n;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  // evo refuses a covariance of rank < 2 (points on a line or a single point).
  if ((d.array() > std::numeric_limits<double>::epsilon()).count() < 2)
    throw Error("degenerate point set (collinear or identical positions): Umeyama alignment is not possible");
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;  // no reflection
  Similarity r;
  r.R = svd.matrixU() * S * svd.matrixV().transpose();
  r.s = with_scale ? (d.asDiagonal() * S).trace() / sigma_x : 1.0;
  r.t = my - r.s * r.R * mx;
  return r;
}

std::vector<SE3> apply_similarity(const Similarity& S, const std::vector<SE3>& poses) {
  const SO3 R = SO3::from_matrix(S.R);
  std::vector<SE3> out;
  out.reserve(poses.size());
  for (const auto& P : poses) out.emplace_back(R * P.so3(), S.s * (S.R * P.translation()) + S.t);
  return out;
}

Similarity align(const std::vector<SE3>& ref, const std::vector<SE3>& est, Alignment a) {
  check_same_size(ref, est);
  if (a == Alignment::None) return {};
  std::vector<Eigen::Vector3d> x, y;
  for (std::size_t i = 0; i < ref.size(); ++i) x.push_back(est[i].translation()), y.push_back(ref[i].translation());
  return umeyama(x, y, a == Alignment::Sim3);
}

ErrorStats error_stats(std::vector<double> e) {
  ErrorStats s;
  s.count = e.size();
  if (e.empty()) return s;
  const double n = static_cast<double>(e.size());
  for (double v : e) s.sse += v * v;
  s.mean = std::accumulate(e.begin(), e.end(), 0.0) / n;
  s.rmse = std::sqrt(s.sse / n);
  double var = 0;
  for (double v : e) var += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(var / n);  // population std, as numpy
  std::sort(e.begin(), e.end());
  s.min = e.front();
  s.max = e.back();
  const std::size_t h = e.size() / 2;
  s.median = e.size() % 2 ? e[h] : 0.5 * (e[h - 1] + e[h]);
  return s;
}

std::vector<double> ape_translation(const std::vector<SE3>& ref, const std::vector<SE3>& est) {
  check_same_size(ref, est);
  std::vector<double> e(ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) e[i] = (est[i].translation() - ref[i].translation()).norm();
  return e;
}

std::vector<double> accumulated_distances(const std::vector<SE3>& poses) {
  std::vector<double> d(poses.size(), 0.0);
  for (std::size_t i = 1; i < poses.size(); ++i)
    d[i] = d[i - 1] + (poses[i].translation() - poses[i - 1].translation()).norm();
  return d;
}

IdPairs pairs_by_path(const std::vector<SE3>& poses, double delta, bool all_pairs, double tol) {
  if (!(delta > 0)) throw Error("RPE delta must be positive, got " + num(delta) + " m");
  IdPairs pairs;
  if (poses.size() < 2) return pairs;
  if (all_pairs) {
    // evo: closest accumulated distance to delta among j > i, accepted within tol.
    const auto dist = accumulated_distances(poses);
    for (std::size_t i = 0; i + 1 < dist.size(); ++i) {
      const double target = dist[i] + delta;
      auto it = std::lower_bound(dist.begin() + static_cast<std::ptrdiff_t>(i) + 1, dist.end(), target);
      // The candidates are it and the one before (if after i); on a tie np.argmin takes the earlier.
      std::size_t j = dist.size();
      double best = std::numeric_limits<double>::infinity();
      for (auto c : {std::prev(it), it}) {
        if (c <= dist.begin() + static_cast<std::ptrdiff_t>(i) || c == dist.end()) continue;
        // A run of equal distances (standstill): argmin takes its first element.
        auto first = std::lower_bound(dist.begin() + static_cast<std::ptrdiff_t>(i) + 1, c + 1, *c);
        const double r = std::abs((*first - dist[i]) - delta);
        if (r < best) best = r, j = static_cast<std::size_t>(first - dist.begin());
      }
      if (j < dist.size() && best <= tol) pairs.emplace_back(i, j);
    }
    return pairs;
  }
  // evo consecutive mode: the path restarts where it reached delta. Note evo does not
  // start at pose 0: the first id is the first pose at path >= delta.
  std::vector<std::size_t> ids;
  double path = 0;
  for (std::size_t i = 1; i < poses.size(); ++i) {
    path += (poses[i].translation() - poses[i - 1].translation()).norm();
    if (path >= delta) ids.push_back(i), path = 0;
  }
  for (std::size_t k = 1; k < ids.size(); ++k) pairs.emplace_back(ids[k - 1], ids[k]);
  return pairs;
}

std::vector<double> rpe_translation(const std::vector<SE3>& ref, const std::vector<SE3>& est, const IdPairs& pairs) {
  check_same_size(ref, est);
  std::vector<double> e;
  e.reserve(pairs.size());
  for (const auto& [i, j] : pairs) {
    const SE3 dQ = ref[i].inverse() * ref[j];
    const SE3 dP = est[i].inverse() * est[j];
    e.push_back((dQ.inverse() * dP).translation().norm());
  }
  return e;
}

std::map<double, double> rpe_for_each(const std::vector<SE3>& ref, const std::vector<SE3>& est,
                                      const std::vector<double>& bins, double rel_tol) {
  std::map<double, double> out;
  for (double bin : bins) {
    const auto pairs = pairs_by_path(ref, bin, true, bin * rel_tol);
    if (!pairs.empty()) out[bin] = error_stats(rpe_translation(ref, est, pairs)).mean;
  }
  return out;
}

KittiRpe kitti_rpe(const std::vector<SE3>& ref, const std::vector<SE3>& est, const std::vector<double>& lengths,
                   std::size_t step) {
  check_same_size(ref, est);
  if (step == 0) throw Error("KITTI RPE step must be at least 1");
  const auto dist = accumulated_distances(ref);
  std::map<double, std::pair<double, std::size_t>> sum;  // length -> (sum of t_err/len, count)
  KittiRpe r;
  double total = 0;
  for (std::size_t first = 0; first < ref.size(); first += step) {
    for (double len : lengths) {
      // devkit lastFrameFromSegmentLength: first frame with dist > dist[first] + len.
      const auto it = std::upper_bound(dist.begin() + static_cast<std::ptrdiff_t>(first), dist.end(), dist[first] + len);
      if (it == dist.end()) continue;
      const auto last = static_cast<std::size_t>(it - dist.begin());
      const SE3 dQ = ref[first].inverse() * ref[last];
      const SE3 dP = est[first].inverse() * est[last];
      const double err = (dP.inverse() * dQ).translation().norm() / len;
      auto& [s, c] = sum[len];
      s += err;
      ++c;
      total += err;
      ++r.segments;
    }
  }
  for (const auto& [len, sc] : sum) r.by_length[len] = 100.0 * sc.first / static_cast<double>(sc.second);
  if (r.segments) r.percent = 100.0 * total / static_cast<double>(r.segments);
  return r;
}

TrajectoryMetrics evaluate(const io::Trajectory& ref, const io::Trajectory& est, const MetricsOptions& opt) {
  Associated a = associate(ref, est, opt.by_index, opt.max_diff_s);
  TrajectoryMetrics m;
  m.associated_poses = a.ref.size();
  m.aligned_with = opt.align;
  m.alignment = align(a.ref, a.est, opt.align);
  if (opt.align != Alignment::None) a.est = apply_similarity(m.alignment, a.est);
  m.ate = error_stats(ape_translation(a.ref, a.est));
  m.rpe_delta_m = opt.rpe_delta_m;
  m.rpe = error_stats(rpe_translation(
      a.ref, a.est, pairs_by_path(a.est, opt.rpe_delta_m, opt.all_pairs, opt.rpe_delta_m * opt.all_pairs_rel_tol)));
  m.kitti = kitti_rpe(a.ref, a.est);
  m.path_length_m = a.ref.empty() ? 0.0 : accumulated_distances(a.ref).back();
  return m;
}

nlohmann::json to_json(const TrajectoryMetrics& m) {
  const auto stats = [](const ErrorStats& s) {
    return nlohmann::json{{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
                          {"min", s.min},   {"max", s.max},   {"count", s.count}};
  };
  nlohmann::json by_length = nlohmann::json::object();
  for (const auto& [len, pct] : m.kitti.by_length) by_length[num(len)] = pct;
  return {{"ate_rmse_m", m.ate.rmse},
          {"ate", stats(m.ate)},
          {"rpe_delta_m", m.rpe_delta_m},
          {"rpe", stats(m.rpe)},
          {"rpe_percent", m.kitti.percent},
          {"rpe_percent_by_length", by_length},
          {"path_length_m", m.path_length_m},
          {"associated_poses", m.associated_poses},
          {"aligned_with", to_string(m.aligned_with)}};
}

nlohmann::json odometry_block(const io::Trajectory& gt, const io::Trajectory& est) {
  MetricsOptions opt;
  opt.align = Alignment::SE3;
  const nlohmann::json j = to_json(evaluate(gt, est, opt));
  return {{"ate_rmse_m", j["ate_rmse_m"]},
          {"rpe_percent", j["rpe_percent"]},
          {"rpe_percent_by_length", j["rpe_percent_by_length"]},
          {"path_length_m", j["path_length_m"]},
          {"rpe_delta_m", j["rpe_delta_m"]},
          {"rpe", j["rpe"]},
          {"ate", j["ate"]}};
}

}  // namespace sylva::eval
