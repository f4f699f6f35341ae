#include "sylva/viz/report_html.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "sylva/core/file_util.hpp"
#include "sylva/viz/svg.hpp"
#include "sylva/viz/trajectory_error.hpp"

namespace sylva::viz {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string fmt(const json& v, const char* f = "%.3f") {
  if (v.is_number_integer() || v.is_number_unsigned()) return std::to_string(v.get<long long>());
  if (v.is_number()) {
    char b[48];
    std::snprintf(b, sizeof b, f, v.get<double>());
    return b;
  }
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

// (label, value) rows of the keys that exist.
void headline(std::ostringstream& s, const json& r) {
  std::vector<std::pair<std::string, std::string>> rows;
  auto add = [&](const std::string& label, const json* v, const char* f = "%.3f", const std::string& unit = "") {
    if (v && !v->is_null()) rows.emplace_back(label, fmt(*v, f) + unit);
  };
  auto at = [&](std::initializer_list<const char*> path) -> const json* {
    const json* j = &r;
    for (const char* k : path) {
      if (!j->is_object() || !j->contains(k)) return nullptr;
      j = &(*j)[k];
    }
    return j;
  };
  add("input", at({"input"}));
  add("frames", at({"frames"}));
  add("end-to-end rate", at({"hz"}), "%.2f", " Hz");
  add("ATE (SE(3) aligned)", at({"odometry", "ate_rmse_m"}), "%.3f", " m");
  add("RPE", at({"odometry", "rpe_percent"}), "%.2f", " %");
  add("path length", at({"odometry", "path_length_m"}), "%.1f", " m");
  add("classification mIoU", at({"classification", "miou"}), "%.1f", " %");
  add("traversability accuracy (points)", at({"classification", "traversability_accuracy"}), "%.1f", " %");
  add("voxel traversability accuracy", at({"map", "voxel_traversability_accuracy"}), "%.4f");
  add("occupied voxels", at({"map", "voxels_occupied"}));
  add("map memory", at({"map", "memory_mb"}), "%.1f", " MB");
  add("grid false obstacles", at({"grid", "false_obstacle_percent"}), "%.2f", " %");
  add("grid obstacle recall", at({"grid", "obstacle_recall"}), "%.4f");
  add("steep cells standard", at({"grid", "steep_cells_standard"}));
  add("steep cells merged", at({"grid", "steep_cells_merged"}));
  add("peak RSS", at({"peak_rss_mb"}), "%.0f", " MB");
  if (const json* i = at({"interrupted"}); i && i->is_boolean() && i->get<bool>()) rows.emplace_back("interrupted", "yes (Ctrl-C)");
  s << "<table class=\"head\">";
  for (const auto& [k, v] : rows) s << "<tr><th>" << escape_xml(k) << "</th><td>" << escape_xml(v) << "</td></tr>";
  s << "</table>\n";
}

std::vector<fs::path> pngs(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const char* sub : {"", "figures", "map", "layers"}) {
    std::error_code ec;
    const fs::path d = dir / sub;
    if (!fs::is_directory(d, ec)) continue;
    std::vector<fs::path> here;
    for (const auto& e : fs::directory_iterator(d, ec))
      if (e.is_regular_file() && e.path().extension() == ".png") here.push_back(e.path());
    std::sort(here.begin(), here.end());
    out.insert(out.end(), here.begin(), here.end());
  }
  return out;
}

}  // namespace

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  o.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = std::uint8_t(bytes[i]), b1 = i + 1 < bytes.size() ? std::uint8_t(bytes[i + 1]) : 0,
                        b2 = i + 2 < bytes.size() ? std::uint8_t(bytes[i + 2]) : 0;
    const std::uint32_t v = b0 << 16 | b1 << 8 | b2;
    o += k[v >> 18 & 63], o += k[v >> 12 & 63];
    o += i + 1 < bytes.size() ? k[v >> 6 & 63] : '=';
    o += i + 2 < bytes.size() ? k[v & 63] : '=';
  }
  return o;
}

std::string report_html(const std::string& dir, const json& r, const io::Trajectory& estimate,
                        const std::optional<io::Trajectory>& truth) {
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>sylva report</title>\n<style>"
       "body{font-family:sans-serif;margin:2em;max-width:1400px;color:#222}h2{margin-top:1.5em;border-bottom:1px solid #ccc}"
       "table.head th{text-align:left;padding-right:2em;font-weight:normal;color:#555}table.head td{font-weight:bold}"
       "figure{display:inline-block;margin:0 1em 1em 0;vertical-align:top}figcaption{font-size:12px;color:#555}"
       "img{max-width:100%;image-rendering:pixelated}</style></head><body>\n";
  s << "<h1>sylva report</h1>\n<p>" << escape_xml(r.value("sylva_version", std::string("sylva"))) << " &middot; " << escape_xml(dir)
    << "</p>\n<h2>Headline figures</h2>\n";
  headline(s, r);
  if (r.contains("timing_ms") && r["timing_ms"].is_object()) {
    std::vector<Bar> bars;
    for (const auto& [stage, t] : r["timing_ms"].items())
      if (t.is_object() && t.contains("mean")) bars.push_back({stage, t["mean"].get<double>(), t.value("p95", 0.0)});
    s << "<h2>Time per frame and stage</h2>\n<p>Bars: mean; red marks: p95 (ms per frame).</p>\n" << svg_bar_chart(bars, "ms") << "\n";
  }
  if (truth && !estimate.empty()) {
    if (const std::optional<AlignedTruth> a = align_truth(*truth, estimate)) {
      s << "<h2>Trajectory error over distance</h2>\n<p>Position error of the estimate against the ground truth ("
        << (a->se3_aligned ? "SE(3) aligned, as the ATE" : "anchored at the first pose: the path is too short to align")
        << ").</p>\n" << svg_line_chart(a->distance_m, a->error_m, "distance travelled (m)", "position error (m)") << "\n";
    }
  }
  const std::vector<fs::path> images = pngs(dir);
  if (!images.empty()) s << "<h2>Images</h2>\n";
  for (const fs::path& p : images) {
    const std::string rel = fs::relative(p, dir).string();
    s << "<figure><img alt=\"" << escape_xml(rel) << "\" src=\"data:image/png;base64," << base64(read_file(p.string()))
      << "\"><figcaption>" << escape_xml(rel) << "</figcaption></figure>\n";
  }
  s << "</body></html>\n";
  return s.str();
}

void write_report_html(const std::string& dir, const json& report, const io::Trajectory& estimate,
                       const std::optional<io::Trajectory>& truth) {
  write_file_atomic((fs::path(dir) / "report.html").string(), report_html(dir, report, estimate, truth));
}

}  // namespace sylva::viz
