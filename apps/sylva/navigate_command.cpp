#include "navigate_command.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "interrupt.hpp"
#include "sylva/navigation/navigate.hpp"
#include "sylva/pipeline/system_config.hpp"

namespace sylva::app {
namespace {

void add_common(CLI::App* c, NavigateArgs& a) {
  c->add_option("--preset", a.preset, "Simulated world and platform: ugv-trail, harvester, backpack-forest")->capture_default_str();
  c->add_option("--out", a.out, "Output directory")->required();
  c->add_option("--distance", a.distance, "Metres of trail to drive")->capture_default_str();
  c->add_option("--time-limit", a.time_limit, "Simulated seconds before giving up (0: 60 + 3 x distance / cruise speed)");
  c->add_option("--config", a.config, "YAML overriding the pipeline's defaults (sylva config)");
  c->add_option("--model", a.model, "Traversability network (default models/traversability.pt)");
}

navigation::NavigateRequest request(const NavigateArgs& a, std::uint64_t seed, const std::string& map, const std::string& out) {
  navigation::NavigateRequest r;
  r.preset = a.preset;
  r.seed = seed;
  r.out = out;
  r.map = navigation::parse_map_variant(map);
  r.distance = a.distance;
  r.time_limit_s = a.time_limit;
  r.model = a.model;
  r.config = pipeline::load_system_config(a.config);
  return r;
}

void print_summary(const nlohmann::json& n) {
  std::printf("%-9s reached=%s interventions=%d (collisions %d, stuck %d) per100m=%.2f driven=%.1f m speed=%.2f m/s "
              "path_ratio=%.2f sim=%.0f s planner=%.1f ms\n",
              n["map"].get<std::string>().c_str(), n["reached"].get<bool>() ? "yes" : "no", n["interventions"].get<int>(),
              n["collisions"].get<int>(), n["stuck"].get<int>(), n["interventions_per_100m"].get<double>(),
              n["driven_m"].get<double>(), n["mean_speed_mps"].get<double>(), n["path_ratio"].get<double>(),
              n["sim_time_s"].get<double>(), n["planner_ms"]["mean"].get<double>());
}

navigation::NavigateCallbacks callbacks(const InterruptGuard& guard, bool progress) {
  (void)progress;  // the loop prints one line per run
  navigation::NavigateCallbacks cb;
  cb.warning = [](const std::string& w) { std::cerr << "sylva: warning: " << w << "\n"; };
  cb.stop = &guard.stop();
  return cb;
}

}  // namespace

NavigateCommands add_navigate_commands(CLI::App& app, NavigateArgs& a) {
  NavigateCommands c;
  c.navigate = app.add_subcommand("navigate", "Closed loop in the simulated forest: plan on sylva's map, drive, count interventions");
  add_common(c.navigate, a);
  c.navigate->add_option("--seed", a.seed, "World seed")->capture_default_str();
  c.navigate->add_option("--map", a.map, "Map the planner uses: merged (semantic grid), elevation (geometry only), vdb")->capture_default_str();
  c.bench = app.add_subcommand("navigate-bench", "The three map variants on N seeds: one table of interventions");
  add_common(c.bench, a);
  c.bench->add_option("--seeds", a.seeds, "World seeds")->required()->delimiter(',');
  c.bench->add_option("--maps", a.maps, "Map variants")->delimiter(',')->capture_default_str();
  return c;
}

int run_navigate_command(const NavigateCommands& c, const NavigateArgs& a, bool progress) {
  if (!*c.navigate && !*c.bench) return -1;
  InterruptGuard guard;
  if (*c.navigate) {
    const nlohmann::json report = navigation::run_navigation(request(a, a.seed, a.map, a.out), callbacks(guard, progress));
    print_summary(report["navigation"]);
    return 0;
  }
  std::printf("%-6s %-9s %-7s %5s %5s %5s %8s %7s %6s %6s %8s\n", "seed", "map", "reached", "int", "coll", "stuck",
              "int/100m", "driven", "m/s", "ratio", "wall_s");
  for (std::uint64_t seed : a.seeds)
    for (const std::string& map : a.maps) {
      const std::string out = (std::filesystem::path(a.out) / ("s" + std::to_string(seed) + "_" + map)).string();
      const nlohmann::json r = navigation::run_navigation(request(a, seed, map, out), callbacks(guard, progress));
      const nlohmann::json& n = r["navigation"];
      std::printf("%-6llu %-9s %-7s %5d %5d %5d %8.2f %7.1f %6.2f %6.2f %8.0f\n", (unsigned long long)seed, map.c_str(),
                  n["reached"].get<bool>() ? "yes" : "no", n["interventions"].get<int>(), n["collisions"].get<int>(),
                  n["stuck"].get<int>(), n["interventions_per_100m"].get<double>(), n["driven_m"].get<double>(),
                  n["mean_speed_mps"].get<double>(), n["path_ratio"].get<double>(), r["wall_s"].get<double>());
      std::fflush(stdout);
      if (guard.stop().load()) return 0;
    }
  return 0;
}

}  // namespace sylva::app
