#include "sylva/io/trajectory.hpp"

#include <algorithm>

#include <cstdio>
#include <sstream>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/text.hpp"

namespace sylva::io {
namespace {

bool is_comment_or_blank(const std::vector<std::string_view>& tok) { return tok.empty() || tok[0][0] == '#'; }

// Decreasing stamps are an error; equal ones are accepted, since real ground truth has
// them (TUM fr2/desk repeats 1311868229.5760) and evo reads such files too.
void check_sorted(const Trajectory& t, const std::string& source) {
  for (std::size_t i = 1; i < t.stamps.size(); ++i)
    if (!(t.stamps[i] >= t.stamps[i - 1]))
      throw Error("timestamps go backwards at pose " + std::to_string(i + 1), source);
}

// Calls record(tokens, "file:line") for each line that is not blank or a '#' comment.
template <class Fn>
void for_each_record(std::string_view text, const std::string& source, Fn&& record) {
  const auto lines = split_lines(text);
  for (std::size_t li = 0; li < lines.size(); ++li) {
    const auto tok = split_whitespace(lines[li]);
    if (is_comment_or_blank(tok)) continue;
    record(tok, source + ":" + std::to_string(li + 1));
  }
}

}  // namespace

Trajectory parse_tum(std::string_view text, const std::string& source) {
  Trajectory t;
  for_each_record(text, source, [&](const std::vector<std::string_view>& tok, const std::string& where) {
    if (tok.size() != 8)
      throw Error("TUM line has " + std::to_string(tok.size()) + " values, expected 8 (t tx ty tz qx qy qz qw)",
                  where);
    double v[8];
    for (int k = 0; k < 8; ++k) v[k] = parse_double(tok[k], "TUM pose", where);
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (!(std::abs(q.norm() - 1.0) < 1e-2))
      throw Error("quaternion norm " + std::to_string(q.norm()) + " is not 1", where);
    t.stamps.push_back(v[0]);
    t.poses.emplace_back(q, Eigen::Vector3d(v[1], v[2], v[3]));
  });
  if (t.empty()) throw Error("trajectory holds no poses", source);
  check_sorted(t, source);
  return t;
}

Trajectory read_tum(const std::string& path) { return parse_tum(read_file(path), path); }

void write_tum(const std::string& path, const Trajectory& traj) {
  if (traj.stamps.size() != traj.poses.size()) throw Error("trajectory stamps and poses differ in count", path);
  write_file_atomic(path, [&](std::ostream& os) {
    char buf[256];
    for (std::size_t i = 0; i < traj.size(); ++i) {
      const auto& p = traj.poses[i];
      const auto& q = p.so3().quaternion();
      const auto& x = p.translation();
      std::snprintf(buf, sizeof buf, "%.9f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", traj.stamps[i], x.x(), x.y(), x.z(),
                    q.x(), q.y(), q.z(), q.w());
      os << buf;
    }
  });
}

Trajectory parse_kitti_poses(std::string_view text, const std::string& source) {
  Trajectory t;
  for_each_record(text, source, [&](const std::vector<std::string_view>& tok, const std::string& where) {
    if (tok.size() != 12)
      throw Error("KITTI pose line has " + std::to_string(tok.size()) + " values, expected 12 (3x4 row-major)", where);
    Eigen::Matrix<double, 3, 4> M;
    for (int k = 0; k < 12; ++k) M(k / 4, k % 4) = parse_double(tok[k], "KITTI pose", where);
    const Eigen::Matrix3d R = M.leftCols<3>();
    if (!((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-2) || R.determinant() < 0)
      throw Error("pose rotation is not a rotation matrix", where);
    t.stamps.push_back(static_cast<double>(t.poses.size()));
    t.poses.push_back(SE3::from_matrix(M));
  });
  if (t.empty()) throw Error("trajectory holds no poses", source);
  return t;
}

std::vector<double> read_kitti_times(const std::string& times_path) {
  const std::string text = read_file(times_path);
  std::vector<double> stamps;
  for_each_record(text, times_path, [&](const std::vector<std::string_view>& tok, const std::string& where) {
    if (tok.size() != 1) throw Error("times line must hold one number", where);
    stamps.push_back(parse_double(tok[0], "time", where));
  });
  for (std::size_t i = 1; i < stamps.size(); ++i)
    if (!(stamps[i] >= stamps[i - 1])) throw Error("timestamps go backwards at line " + std::to_string(i + 1), times_path);
  return stamps;
}

Trajectory read_kitti_poses(const std::string& path, const std::string& times_path) {
  Trajectory t = parse_kitti_poses(read_file(path), path);
  if (times_path.empty()) return t;
  std::vector<double> stamps = read_kitti_times(times_path);
  if (stamps.size() != t.size())
    throw Error("times file has " + std::to_string(stamps.size()) + " stamps for " + std::to_string(t.size()) +
                    " poses",
                times_path);
  t.stamps = std::move(stamps);
  check_sorted(t, times_path);
  return t;
}

void write_kitti_poses(const std::string& path, const Trajectory& traj) {
  write_file_atomic(path, [&](std::ostream& os) {
    char buf[512];
    for (const auto& p : traj.poses) {
      const Eigen::Matrix<double, 3, 4> M = p.matrix3x4();
      std::snprintf(buf, sizeof buf, "%.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e\n", M(0, 0),
                    M(0, 1), M(0, 2), M(0, 3), M(1, 0), M(1, 1), M(1, 2), M(1, 3), M(2, 0), M(2, 1), M(2, 2), M(2, 3));
      os << buf;
    }
  });
}

double path_length(const Trajectory& traj) {
  double len = 0.0;
  for (std::size_t i = 1; i < traj.size(); ++i)
    len += (traj.poses[i].translation() - traj.poses[i - 1].translation()).norm();
  return len;
}

SE3 pose_at(const Trajectory& traj, double t) {
  const std::vector<double>& stamps = traj.stamps;
  if (stamps.empty() || stamps.size() != traj.poses.size()) throw Error("pose_at needs a non-empty trajectory");
  const auto it = std::lower_bound(stamps.begin(), stamps.end(), t);
  if (it == stamps.begin()) return traj.poses.front();
  if (it == stamps.end()) return traj.poses.back();
  const std::size_t j = std::size_t(it - stamps.begin());
  const double span = stamps[j] - stamps[j - 1];
  return span > 0.0 ? interpolate(traj.poses[j - 1], traj.poses[j], (t - stamps[j - 1]) / span) : traj.poses[j];
}

}  // namespace sylva::io
