#include "classifier_impl.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/learning/labels.hpp"

extern "C" void openblas_set_num_threads(int) __attribute__((weak));

namespace sylva::learning {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json config_json(const NetConfig& c) {
  return {{"channels", c.channels}, {"head_width", c.head_width}, {"voxel_size", c.voxel_size},
          {"min_range", c.min_range}, {"max_range", c.max_range}, {"in_features", kInFeatures},
          {"labels", kNumLabels}, {"input", c.input}, {"temperature", c.temperature}};
}

}  // namespace

void configure_threads() {
  static const bool once = [] {
    torch::set_num_threads(1);
    if (openblas_set_num_threads) openblas_set_num_threads(1);
    return true;
  }();
  (void)once;
}

NetPoints net_points(std::vector<Eigen::Vector3f> xyz, const SE3& T_base_lidar, const NetConfig& cfg) {
  NetPoints p;
  p.xyz = std::move(xyz);
  if (cfg.input == "sensor") return p;
  const Eigen::Matrix3f R = T_base_lidar.rotation().cast<float>();
  const Eigen::Vector3f t = T_base_lidar.translation().cast<float>();
  for (auto& q : p.xyz) q = R * q + t;
  p.sensor = t;
  return p;
}

NetPoints net_points(const PointCloud& scan, const SE3& T_base_lidar, const NetConfig& cfg) {
  std::vector<Eigen::Vector3f> xyz(scan.size());
  for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = scan.xyz[i].cast<float>();
  return net_points(std::move(xyz), T_base_lidar, cfg);
}

NetInput prepare(const NetPoints& points, const std::uint16_t* labels, const NetConfig& cfg, int levels) {
  NetInput in;
  voxelize(points, labels, cfg, in.vox);
  build_pyramid(in.vox.grid, levels, in.pyramid);
  in.feats = torch::from_blob(in.vox.feats.data(), {in.vox.size(), kInFeatures}, torch::kFloat32);
  return in;
}

namespace {

// Voxel outputs to per-point scores (temperature applied) and labels.
void point_outputs(const Classifier::Impl& impl, std::size_t n, Classification& c, std::vector<float>* logits) {
  Classifier::Impl::Scratch& s = impl.scratch;
  const int stride = impl.folded.head1.cout;
  const float inv_t = float(1.0 / impl.cfg.temperature);
  s.score.resize(c.voxels);
  s.label.resize(c.voxels);
  for (int v = 0; v < c.voxels; ++v) {
    const float* o = &s.out[std::size_t(v) * stride];
    s.score[v] = 1.f / (1.f + std::exp(-o[0] * inv_t));
    s.label[v] = std::uint8_t(std::max_element(o + 1, o + 1 + kNumLabels) - (o + 1));
  }
  if (logits) logits->assign(n, std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < n; ++i)  // voxel-to-point
    if (const int v = s.vox.point_voxel[i]; v >= 0) {
      c.score[i] = s.score[v], c.label[i] = s.label[v];
      if (logits) (*logits)[i] = s.out[std::size_t(v) * stride];
    }
}

}  // namespace

Classification predict(const Classifier::Impl& impl, const NetPoints& points, std::vector<float>* logits) {
  const std::lock_guard<std::mutex> lock(impl.mutex);
  Classifier::Impl::Scratch& s = impl.scratch;
  const auto t0 = std::chrono::steady_clock::now();
  Classification c;
  voxelize(points, nullptr, impl.cfg, s.vox);
  c.voxels = s.vox.size();
  c.voxelize_ms = ms_since(t0);
  auto t = std::chrono::steady_clock::now();
  build_pyramid(s.vox.grid, impl.net->levels(), s.pyramid);
  c.maps_ms = ms_since(t);
  const std::size_t n = points.xyz.size();
  c.score.assign(n, std::numeric_limits<float>::quiet_NaN());
  c.label.assign(n, kIgnore);
  if (logits) logits->assign(n, std::numeric_limits<float>::quiet_NaN());
  if (c.voxels > 0) {
    t = std::chrono::steady_clock::now();
    infer(impl.folded, s.vox.feats.data(), s.pyramid, s.buf, s.out);
    c.network_ms = ms_since(t);
    t = std::chrono::steady_clock::now();
    point_outputs(impl, n, c, logits);
    c.scores_ms = ms_since(t);
  }
  c.total_ms = ms_since(t0);
  return c;
}

Classifier::Classifier(const NetConfig& cfg) : impl_(std::make_unique<Impl>(cfg)) {
  configure_threads();
  impl_->net->eval();
  impl_->refold();
}
Classifier::~Classifier() = default;
Classifier::Classifier(Classifier&&) noexcept = default;
Classifier& Classifier::operator=(Classifier&&) noexcept = default;

Classifier Classifier::load(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error("model file not found", path);
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    c10::IValue meta;
    if (!archive.try_read("sylva_config", meta)) throw Error("not a sylva model (no sylva_config)", path);
    const auto j = nlohmann::json::parse(meta.toStringRef());
    NetConfig cfg;
    cfg.channels = j.at("channels").get<std::vector<int>>();
    cfg.head_width = j.at("head_width");
    cfg.voxel_size = j.at("voxel_size");
    cfg.min_range = j.at("min_range");
    cfg.max_range = j.at("max_range");
    cfg.input = j.value("input", std::string("sensor"));  // issue-5 models predate the key
    cfg.temperature = j.value("temperature", 1.0);
    if (!(cfg.temperature > 0)) throw Error("model temperature must be positive", path);
    if (j.at("in_features") != kInFeatures || j.at("labels") != kNumLabels) throw Error("model features/labels differ", path);
    Classifier c(cfg);
    c.impl_->net->load(archive);
    c.impl_->net->eval();
    c.impl_->refold();
    return c;
  } catch (const c10::Error& e) {
    throw Error(std::string("cannot read model: ") + e.what_without_backtrace(), path);
  }
}

void Classifier::save(const std::string& path) const {
  torch::serialize::OutputArchive archive;
  impl_->net->save(archive);
  archive.write("sylva_config", c10::IValue(config_json(impl_->cfg).dump()));
  const std::string tmp = path + ".tmp";
  archive.save_to(tmp);
  std::filesystem::rename(tmp, path);
}

Classification Classifier::classify(const PointCloud& scan, const SE3& T_base_lidar) const {
  return predict(*impl_, net_points(scan, T_base_lidar, impl_->cfg));
}
const NetConfig& Classifier::config() const { return impl_->cfg; }
std::int64_t Classifier::parameter_count() const { return learning::parameter_count(*impl_->net); }
std::string Classifier::summary() const { return learning::summary(impl_->net); }

}  // namespace sylva::learning
