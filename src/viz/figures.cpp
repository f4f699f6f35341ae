#include "sylva/viz/figures.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "sylva/core/classes.hpp"
#include "sylva/core/error.hpp"
#include "sylva/viz/annotate.hpp"
#include "sylva/viz/draw.hpp"
#include "sylva/viz/trajectory_error.hpp"

namespace sylva::viz {
namespace fs = std::filesystem;

namespace {

constexpr Rgb kUnknown{48, 48, 48};  // neutral dark grey: in none of the colour maps
constexpr Rgb kSeenFreeColour{130, 130, 130};  // seen by the map, nothing scored there

io::Image8 map_panel(const io::Image8& cells, const Raster& r, int scale) {
  io::Image8 im = upscale(cells, scale);
  draw_scale_bar(im, r.resolution / scale);
  return im;
}

// Pixel of world (x, y) on a map panel of raster r at `scale` px per cell.
Eigen::Vector2d to_pixel(const Raster& r, int scale, const Eigen::Vector3d& p) {
  return {(p.x() - r.origin_x) / r.resolution * scale, (r.rows - (p.y() - r.origin_y) / r.resolution) * scale};
}

void draw_path(io::Image8& im, const Raster& r, int scale, const std::vector<Eigen::Vector3d>& path, Rgb c, int thickness) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector2d a = to_pixel(r, scale, path[i - 1]), b = to_pixel(r, scale, path[i]);
    draw_line(im, a.x(), a.y(), b.x(), b.y(), c, thickness);
  }
  if (!path.empty()) {  // the start
    const Eigen::Vector2d s = to_pixel(r, scale, path.front());
    fill_rect(im, int(s.x()) - 4, int(s.y()) - 4, 9, 9, c);
  }
}

}  // namespace

int display_scale(int rows, int cols) {
  const int side = std::max({rows, cols, 1});
  return std::clamp(600 / side, 1, std::max(1, std::min(16, 4096 / side)));
}

io::Image8 scalar_figure(const Raster& r, Colormap map, double lo, double hi, const std::string& label, const std::string& title) {
  const int s = display_scale(r.rows, r.cols);
  const io::Image8 panel = map_panel(render_scalar(r, map, lo, hi, kUnknown, kSeenFreeColour), r, s);
  return compose(title, {panel, colour_bar(map, lo, hi, label, panel.height)});
}

io::Image8 class_figure(const Raster& r, const std::string& title) {
  std::set<int> present;
  for (float v : r.values)
    if (std::isfinite(v) && v >= 0) present.insert(int(v));
  std::vector<std::pair<std::string, Rgb>> entries;
  for (int c : present) entries.emplace_back(class_name(std::uint16_t(c)), class_colour(c));
  entries.emplace_back("not observed", kUnknown);
  const int s = display_scale(r.rows, r.cols);
  return compose(title, {map_panel(render_classes(r, kUnknown), r, s), legend(entries)});
}

io::Image8 layer_figure(const std::string& name, const Raster& r) {
  if (name.find("class") != std::string::npos) return class_figure(r, name + " (class)");
  if (name.find("slope") != std::string::npos) {
    Raster deg = r;
    for (float& v : deg.values) v = float(v * 180.0 / M_PI);
    return scalar_figure(deg, Colormap::Magma, 0.0, 90.0, "deg", name);
  }
  if (name == "obstacle" || name == "sky") {  // binary layers: 0 / 1
    const Rgb off = colour(Colormap::Cividis, 0.0), on = colour(Colormap::Cividis, 1.0);
    const int s = display_scale(r.rows, r.cols);
    return compose(name, {map_panel(render_scalar(r, Colormap::Cividis, 0.0, 1.0, kUnknown), r, s),
                          legend({{name, on}, {"no " + name, off}, {"not observed", kUnknown}})});
  }
  if (name.find("log_odds") != std::string::npos || name.find("variance") != std::string::npos) {
    const auto [lo, hi] = value_range(r);
    return scalar_figure(r, Colormap::Magma, lo, hi, name.find("variance") != std::string::npos ? "m^2" : "log-odds", name);
  }
  const auto [lo, hi] = value_range(r);  // heights
  return scalar_figure(r, Colormap::Cividis, lo, hi, "m", name);
}

io::Image8 elevation_comparison_figure(const Raster& elevation, const Raster& merged) {
  const auto [lo_e, hi_e] = value_range(elevation);
  const auto [lo_m, hi_m] = value_range(merged);
  const double lo = std::min(lo_e, lo_m), hi = std::max(hi_e, hi_m);
  const int s = display_scale(std::max(elevation.rows, merged.rows), std::max(elevation.cols, merged.cols));
  io::Image8 a = map_panel(render_scalar(elevation, Colormap::Cividis, lo, hi, kUnknown), elevation, s);
  io::Image8 b = map_panel(render_scalar(merged, Colormap::Cividis, lo, hi, kUnknown), merged, s);
  draw_text(a, 8, 8, "standard", kWhite, 2);
  draw_text(b, 8, 8, "merged", kWhite, 2);
  return compose("elevation: standard vs merged", {a, b, colour_bar(Colormap::Cividis, lo, hi, "m", a.height)});
}

io::Image8 trajectory_figure(const Raster& traversability, const std::vector<Eigen::Vector3d>& estimate,
                             const std::vector<Eigen::Vector3d>& truth) {
  const int s = display_scale(traversability.rows, traversability.cols);
  io::Image8 panel = map_panel(render_scalar(traversability, Colormap::Viridis, 0.0, 1.0, kBlack, kSeenFreeColour), traversability, s);
  for (std::uint8_t& v : panel.data) v = std::uint8_t(v * 0.6);  // dimmed: the paths stand out
  draw_scale_bar(panel, traversability.resolution / s);
  const Rgb est_c{255, 255, 255}, truth_c{255, 60, 60};
  draw_path(panel, traversability, s, truth, truth_c, 7);  // wider: it shows beside an estimate on top of it
  draw_path(panel, traversability, s, estimate, est_c, 3);
  std::vector<std::pair<std::string, Rgb>> entries{{"estimate", est_c}};
  if (!truth.empty()) entries.emplace_back("ground truth", truth_c);
  return compose("trajectory over the traversability map", {panel, legend(entries)});
}

void write_map_figures(const std::string& dir, const std::vector<map::OccupiedVoxel>& occupied, double voxel_size,
                       const io::Trajectory& estimate, const std::optional<io::Trajectory>& truth,
                       const map::VdbMap* known, double robot_height) {
  const fs::path out = fs::path(dir) / "figures";
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw Error("cannot create output directory: " + ec.message(), out.string());
  // At most 1024 columns a side (a 100 m x 100 m area at 0.1 m): the figures stay a few MB at most.
  Raster trav = traversability_raster(occupied, voxel_size, 1024, robot_height);
  if (known) mark_known_cells(trav, *known);
  io::write_png((out / "traversability.png").string(),
                scalar_figure(trav, Colormap::Viridis, 0.0, 1.0, "p trav.",
                              "traversability within robot height (D4.4 Fig. 1); grey: seen, nothing scored"));
  const Raster height = occupancy_height_raster(occupied, voxel_size, 1024);
  const auto [lo, hi] = value_range(height);
  io::write_png((out / "occupancy.png").string(),
                scalar_figure(height, Colormap::Magma, lo, hi, "top z m", "occupancy: highest occupied voxel"));
  if (estimate.empty()) return;  // sylva map: no trajectory of its own
  std::vector<Eigen::Vector3d> est, gt;
  for (const SE3& T : estimate.poses) est.push_back(T.translation());
  if (truth)
    if (const std::optional<AlignedTruth> a = align_truth(*truth, estimate))
      for (const SE3& T : a->truth.poses) gt.push_back(T.translation());
  io::write_png((out / "trajectory.png").string(), trajectory_figure(trav, est, gt));
}

}  // namespace sylva::viz
