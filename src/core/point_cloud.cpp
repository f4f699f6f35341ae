#include "sylva/core/point_cloud.hpp"

#include <algorithm>

#include <cmath>

#include "sylva/core/error.hpp"

namespace sylva {

const ExtraField* PointCloud::extra(const std::string& name) const {
  for (const auto& e : extras)
    if (e.name == name) return &e;
  return nullptr;
}

ExtraField* PointCloud::extra(const std::string& name) {
  for (auto& e : extras)
    if (e.name == name) return &e;
  return nullptr;
}

ExtraField& PointCloud::add_extra(const std::string& name) {
  if (ExtraField* e = extra(name)) return *e;
  extras.push_back({name, std::vector<double>(size(), 0.0)});
  return extras.back();
}

void PointCloud::reserve(std::size_t n) {
  xyz.reserve(n);
  intensity.reserve(n);
  time.reserve(n);
  ring.reserve(n);
  label.reserve(n);
}

void PointCloud::check_consistent(const std::string& context) const {
  const std::size_t n = size();
  auto check = [&](std::size_t m, const std::string& field) {
    if (m != 0 && m != n)
      throw Error("field '" + field + "' has " + std::to_string(m) + " values for " + std::to_string(n) +
                      " points",
                  context);
  };
  check(intensity.size(), "intensity");
  check(time.size(), "time");
  check(ring.size(), "ring");
  check(label.size(), "label");
  for (const auto& e : extras) check(e.values.size(), e.name);
}

std::vector<std::string> PointCloud::field_names() const {
  std::vector<std::string> names = {"x", "y", "z"};
  if (has_intensity()) names.push_back("intensity");
  if (has_time()) names.push_back("time");
  if (has_ring()) names.push_back("ring");
  if (has_label()) names.push_back("label");
  for (const auto& e : extras) names.push_back(e.name);
  return names;
}

namespace {
template <class Pred>
PointCloud select_if(const PointCloud& in, std::size_t count, Pred&& index_at) {
  PointCloud out;
  out.stamp = in.stamp;
  auto pick = [&](const auto& src, auto& dst) {
    if (src.empty()) return;
    dst.resize(count);
    for (std::size_t k = 0; k < count; ++k) dst[k] = src[index_at(k)];
  };
  pick(in.xyz, out.xyz);
  pick(in.intensity, out.intensity);
  pick(in.time, out.time);
  pick(in.ring, out.ring);
  pick(in.label, out.label);
  for (const auto& e : in.extras) {
    out.extras.push_back({e.name, {}});
    pick(e.values, out.extras.back().values);
  }
  return out;
}
}  // namespace

PointCloud select(const PointCloud& cloud, const std::vector<std::size_t>& indices) {
  for (std::size_t i : indices)
    if (i >= cloud.size()) throw Error("select: index " + std::to_string(i) + " out of range");
  return select_if(cloud, indices.size(), [&](std::size_t k) { return indices[k]; });
}

PointCloud select(const PointCloud& cloud, const std::vector<bool>& keep) {
  if (keep.size() != cloud.size()) throw Error("select: mask size differs from cloud size");
  std::vector<std::size_t> idx;
  idx.reserve(cloud.size());
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) idx.push_back(i);
  return select(cloud, idx);
}

void transform(PointCloud& cloud, const SE3& T) {
  const Eigen::Matrix3d R = T.rotation();
  const Eigen::Vector3d t = T.translation();
  for (auto& p : cloud.xyz) p = R * p + t;
}

PointCloud transformed(const PointCloud& cloud, const SE3& T) {
  PointCloud out = cloud;
  transform(out, T);
  return out;
}

std::size_t remove_non_finite(PointCloud& cloud) {
  std::vector<bool> keep(cloud.size());
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    keep[i] = cloud.xyz[i].allFinite();
    dropped += keep[i] ? 0 : 1;
  }
  if (dropped) cloud = select(cloud, keep);
  return dropped;
}

std::optional<Bounds> bounds(const PointCloud& cloud) {
  std::optional<Bounds> b;
  for (const auto& p : cloud.xyz) {
    if (!p.allFinite()) continue;
    if (!b) {
      b = Bounds{p, p};
    } else {
      b->min = b->min.cwiseMin(p);
      b->max = b->max.cwiseMax(p);
    }
  }
  return b;
}

std::pair<double, double> scan_time_span(const PointCloud& scan) {
  if (!scan.has_time()) return {scan.stamp, scan.stamp};
  const auto [lo, hi] = std::minmax_element(scan.time.begin(), scan.time.end());
  return {scan.stamp + double(*lo), scan.stamp + double(*hi)};
}

}  // namespace sylva
