#include "classifier_impl.hpp"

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
          {"labels", kNumLabels}};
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

std::vector<Eigen::Vector3f> to_float_points(const PointCloud& scan) {
  std::vector<Eigen::Vector3f> p(scan.size());
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = scan.xyz[i].cast<float>();
  return p;
}

NetInput prepare(const std::vector<Eigen::Vector3f>& points, const std::uint16_t* labels, const NetConfig& cfg,
                 int levels) {
  NetInput in;
  in.vox = voxelize(points, labels, cfg);
  in.pyramid = build_pyramid(in.vox.coords, levels);
  in.feats = torch::from_blob(in.vox.feats.data(), {in.vox.size(), kInFeatures}, torch::kFloat32);
  return in;
}

Classification predict(const Classifier::Impl& impl, const std::vector<Eigen::Vector3f>& points) {
  torch::InferenceMode guard;
  const auto t0 = std::chrono::steady_clock::now();
  Classification c;
  NetInput in = prepare(points, nullptr, impl.cfg, impl.net->levels());
  c.voxels = in.vox.size();
  c.voxelize_ms = ms_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  c.score.assign(points.size(), std::numeric_limits<float>::quiet_NaN());
  c.label.assign(points.size(), kIgnore);
  if (c.voxels > 0) {
    const torch::Tensor out = impl.net->forward(in.feats, in.pyramid);
    c.network_ms = ms_since(t1);
    const torch::Tensor score = torch::sigmoid(out.select(1, 0)).contiguous();
    const torch::Tensor label = out.slice(1, 1).argmax(1).to(torch::kUInt8).contiguous();
    const float* s = score.data_ptr<float>();
    const std::uint8_t* l = label.data_ptr<std::uint8_t>();
    for (std::size_t i = 0; i < points.size(); ++i)  // voxel-to-point
      if (const int v = in.vox.point_voxel[i]; v >= 0) c.score[i] = s[v], c.label[i] = l[v];
  }
  c.total_ms = ms_since(t0);
  return c;
}

Classifier::Classifier(const NetConfig& cfg) : impl_(std::make_unique<Impl>(cfg)) {
  configure_threads();
  impl_->net->eval();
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
    if (j.at("in_features") != kInFeatures || j.at("labels") != kNumLabels) throw Error("model features/labels differ", path);
    Classifier c(cfg);
    c.impl_->net->load(archive);
    c.impl_->net->eval();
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

Classification Classifier::classify(const PointCloud& scan) const { return predict(*impl_, to_float_points(scan)); }
const NetConfig& Classifier::config() const { return impl_->cfg; }
std::int64_t Classifier::parameter_count() const { return learning::parameter_count(*impl_->net); }
std::string Classifier::summary() const { return learning::summary(impl_->net); }

}  // namespace sylva::learning
