#include <filesystem>
#include <optional>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/ply.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/viz/decimate.hpp"
#include "sylva/viz/trajectory_error.hpp"
#include "sylva/viz/viewer.hpp"

namespace sylva::viz {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json positions(const std::vector<SE3>& poses) {
  json a = json::array();
  for (const SE3& T : poses) a.push_back({T.translation().x(), T.translation().y(), T.translation().z()});
  return a;
}

json matrix_rows(const SE3& T) {
  const Eigen::Matrix4d M = T.matrix();
  json a = json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.push_back(M(r, c));
  return a;
}

}  // namespace

ViewerScene load_viewer_scene(const std::string& out_dir, std::size_t max_points) {
  const fs::path dir(out_dir);
  ViewerScene s;
  json& m = s.meta;
  m["dir"] = dir.string();
  json report = json::object();
  if (fs::exists(dir / "report.json")) report = json::parse(read_file((dir / "report.json").string()), nullptr, false);
  if (report.is_discarded()) throw Error("report.json is not valid JSON", (dir / "report.json").string());
  m["report"] = report;
  bool any = false;
  if (fs::exists(dir / "map.ply")) {
    const PointCloud c = io::read_ply((dir / "map.ply").string()).cloud;
    const ExtraField *trav = c.extra("p_trav"), *occ = c.extra("p_occ");
    double voxel = 0.1;
    if (report.contains("map") && report["map"].contains("voxel_size_m")) voxel = report["map"]["voxel_size_m"].get<double>();
    const Decimation d = decimate(c.xyz, max_points, voxel);
    std::vector<float> buf;
    buf.reserve(d.kept.size() * 5);
    for (std::size_t i : d.kept)
      buf.insert(buf.end(), {float(c.xyz[i].x()), float(c.xyz[i].y()), float(c.xyz[i].z()), trav ? float(trav->values[i]) : 0.5f,
                             occ ? float(occ->values[i]) : 1.f});
    s.points.assign(reinterpret_cast<const char*>(buf.data()), buf.size() * sizeof(float));
    m["points"] = {{"count", d.kept.size()}, {"total", c.size()}, {"cell_m", d.cell_m}, {"stride", 5}};
    any = true;
  }
  std::optional<io::Trajectory> est;
  if (fs::exists(dir / "trajectory.tum")) {
    est = io::read_tum((dir / "trajectory.tum").string());
    m["trajectory"] = positions(est->poses);
    any = true;
  }
  // The simulator's truth and rasters, through the input that report.json names.
  const std::string input = report.value("input", std::string());
  SE3 truth_to_est;
  if (!input.empty() && est && report.value("poses", std::string()) != "gt" && fs::exists(fs::path(input) / "gt/poses_scan_end.tum")) {
    if (const auto a = align_truth(io::read_tum((fs::path(input) / "gt/poses_scan_end.tum").string()), *est)) {
      m["truth"] = positions(a->truth.poses);
      truth_to_est = a->truth_to_estimate_at_start;  // the grid rasters were anchored so (pipeline: GridStage::set_anchor)
    }
  }
  if (fs::is_directory(dir / "map") && !input.empty() && fs::exists(fs::path(input) / "sequence.yaml")) {
    const io::RasterMeta r = io::read_sequence_meta(input).raster;
    json layers = json::array();
    for (const char* name : {"merged", "elevation", "ground"})
      if (fs::exists(dir / "map" / (std::string(name) + ".npy"))) layers.push_back(name);
    if (!layers.empty()) {
      m["grid"] = {{"rows", r.rows}, {"cols", r.cols}, {"origin_x", r.origin_x}, {"origin_y", r.origin_y},
                   {"resolution", r.resolution}, {"layers", layers}, {"transform", matrix_rows(truth_to_est)}};
      any = true;
    }
  }
  if (!any) throw Error("no sylva outputs to show (map.ply, trajectory.tum or map/*.npy)", dir.string());
  return s;
}

}  // namespace sylva::viz
