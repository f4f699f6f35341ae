#include "sylva/navigation/navigate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "controller.hpp"
#include "figure.hpp"
#include "live_source.hpp"
#include "vdb_projection_stage.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/grid/semantic_grid.hpp"
#include "sylva/learning/classifier.hpp"
#include "sylva/pipeline/classification_stage.hpp"
#include "sylva/pipeline/grid_stage.hpp"
#include "sylva/pipeline/odometry_stage.hpp"
#include "sylva/pipeline/runner.hpp"
#include "sylva/pipeline/system.hpp"
#include "sylva/viz/report_html.hpp"

namespace sylva::navigation {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The stages of `sylva run` that the variant's map needs: LIO always; the network for the merged
// grid's classes and the VDB map's traversability; the VDB map; the grid (geometry only for the
// elevation map, whose layer does not use classes).
void add_stages(pipeline::Runner& runner, const NavigateRequest& r, const pipeline::SourceInfo& s) {
  pipeline::OdometryStage::Options o;
  o.min_range = std::max(r.config.map.min_range, s.lidar_min_range);
  o.keep_scan = false;
  runner.add(pipeline::OdometryStage::lio(r.config.odometry, s, o));
  if (r.map != MapVariant::Elevation) {
    learning::configure_threads();
    runner.add(std::make_unique<pipeline::ClassificationStage>(
        learning::Classifier::load(r.model.empty() ? pipeline::default_model_path() : r.model), s));
  }
  if (r.map == MapVariant::Vdb) {
    auto& map = static_cast<pipeline::MapStage&>(runner.add(std::make_unique<pipeline::MapStage>(r.config.map, s)));
    const std::size_t every = std::max<std::size_t>(1, std::size_t(std::lround(r.planner.replan_period_s / s.period)));
    runner.add(std::make_unique<VdbProjectionStage>(map, r.planner, s.robot_height, every));
  } else {
    grid::GridConfig gc = r.config.grid;
    gc.min_range = std::max(gc.min_range, o.min_range);
    const auto semantics = r.map == MapVariant::Merged ? pipeline::GridSemantics::Network : pipeline::GridSemantics::Geometry;
    auto grid = std::make_unique<pipeline::GridStage>(gc, s.robot_height, semantics, s);
    grid->snapshot_layers({grid::layer::kMerged, grid::layer::kElevation, grid::layer::kSlopeMerged,
                           grid::layer::kSlopeElevation, grid::layer::kObstacle});
    runner.add(std::move(grid));
  }
}

json percentiles(std::vector<double> v) {
  if (v.empty()) return json{{"mean", 0.0}, {"p95", 0.0}, {"max", 0.0}};
  double sum = 0.0;
  for (double x : v) sum += x;
  std::sort(v.begin(), v.end());
  return json{{"mean", sum / double(v.size())}, {"p95", v[std::min(v.size() - 1, std::size_t(0.95 * double(v.size())))]}, {"max", v.back()}};
}

json navigation_block(const NavigateRequest& r, const LiveSimulator& sim, const Controller& c) {
  const InterventionLog& log = sim.interventions();
  const double distance = sim.route().length();
  const Eigen::Vector2d goal = sim.route().points().back();
  const double to_goal = (sim.state().xy() - goal).norm();
  json events = json::array();
  for (const Intervention& e : log.events()) events.push_back({{"t", e.t}, {"x", e.xy.x()}, {"y", e.xy.y()}, {"kind", e.kind}, {"object", e.object}});
  const Navigator* nav = c.navigator() ? &*c.navigator() : nullptr;
  const double sim_t = sim.time();
  return json{{"map", to_string(r.map)},
              {"reached", to_goal < 2.0},
              {"arrived_by_odometry", nav && nav->arrived()},
              {"timed_out", c.timed_out()},
              {"goal_error_m", to_goal},
              {"distance_m", distance},
              {"progress_m", sim.route().progress(sim.state().xy())},
              {"driven_m", sim.driven_m()},
              {"interventions", log.events().size()},
              {"collisions", log.collisions()},
              {"stuck", log.stuck()},
              {"interventions_per_100m", distance > 0 ? 100.0 * double(log.events().size()) / distance : 0.0},
              {"mean_speed_mps", sim_t > 0 ? sim.driven_m() / sim_t : 0.0},
              {"path_ratio", distance > 0 ? sim.driven_m() / distance : 0.0},
              {"sim_time_s", sim_t},
              {"replans", nav ? nav->replans() : 0},
              {"planner_ms", percentiles(nav ? nav->planner_ms() : std::vector<double>{})},
              {"events", events}};
}

io::Trajectory truth_at(const LiveSimulator& sim, const io::Trajectory& estimate) {
  io::Trajectory t;
  t.stamps = estimate.stamps;
  for (double s : estimate.stamps) t.poses.push_back(sim.pose_at(s));
  return t;
}

}  // namespace

nlohmann::json run_navigation(const NavigateRequest& r, const NavigateCallbacks& cb) {
  if (r.out.empty()) throw Error("navigate needs --out DIR");
  pipeline::validate(r.config);
  const auto t0 = std::chrono::steady_clock::now();
  LiveSimulator sim(sim::preset(r.preset), r.seed, r.distance, r.planner.platform, r.interventions);
  const double limit = r.time_limit_s > 0 ? r.time_limit_s : 60.0 + 3.0 * sim.route().length() / r.planner.cruise_speed;
  const std::size_t max_frames = std::size_t(std::ceil(limit / sim.period())) + 2;
  Handshake handshake;
  LiveSource source(sim, handshake, max_frames);
  std::atomic<bool> stop{false};
  pipeline::Runner runner(source, r.config.runner, pipeline::RunnerCallbacks{cb.warning, &stop});
  add_stages(runner, r, source.info());
  Controller controller(r.planner, r.map, sim, handshake, limit, stop);
  controller.set_interrupt(cb.stop);
  runner.observe(controller);
  for (std::size_t k = 0; k < Handshake::kLatency; ++k) handshake.issue(k, {});  // at rest before the first scan

  const pipeline::RunStats stats = runner.run();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  fs::create_directories(fs::path(r.out) / "figures");
  io::write_tum((fs::path(r.out) / "trajectory.tum").string(), controller.estimate());
  const io::Trajectory truth = truth_at(sim, controller.estimate());
  io::write_tum((fs::path(r.out) / "truth.tum").string(), truth);
  json report;
  report["command"] = "navigate";
  report["input"] = {{"preset", r.preset}, {"seed", r.seed}, {"distance_m", r.distance}, {"kind", source.info().kind}};
  report["navigation"] = navigation_block(r, sim, controller);
  report["frames"] = stats.processed;
  report["wall_s"] = wall;
  report["cpu_ms"] = stats.cpu_ms_total;
  report["skipped"] = stats.skipped;
  write_navigation_figure((fs::path(r.out) / "figures" / "navigation.png").string(), sim, controller.estimate(), truth);
  write_file_atomic((fs::path(r.out) / "report.json").string(), report.dump(2) + "\n");
  viz::write_report_html(r.out, report, controller.estimate(), truth);
  return report;
}

}  // namespace sylva::navigation
