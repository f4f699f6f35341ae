#pragma once
// DIR/report.html beside report.json: headline figures, the per-stage timing plot, the trajectory
// error over distance and every PNG of DIR, embedded (base64), so that the page works offline and
// when copied alone.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "sylva/io/trajectory.hpp"

namespace sylva::viz {

std::string base64(const std::string& bytes);

// The page for a report.json (any command's: blocks that are absent are left out) and the PNGs
// found in dir, dir/figures, dir/map and dir/layers; the error plot needs the estimate and truth.
std::string report_html(const std::string& dir, const nlohmann::json& report, const io::Trajectory& estimate,
                        const std::optional<io::Trajectory>& truth);
// Writes dir/report.html atomically.
void write_report_html(const std::string& dir, const nlohmann::json& report, const io::Trajectory& estimate = {},
                       const std::optional<io::Trajectory>& truth = std::nullopt);

}  // namespace sylva::viz
