// `sylva navigate` end to end on a short stretch of trail (issue 23): the closed loop runs, the
// report's navigation block is filled in from the truth, and the same seed and flags give the
// same report (timings aside) and the same trajectory.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "sylva/core/error.hpp"
#include "sylva/navigation/navigate.hpp"

using namespace sylva;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

nlohmann::json without_timing(nlohmann::json r) {
  r.erase("wall_s");
  r.erase("cpu_ms");
  r["navigation"].erase("planner_ms");
  return r;
}

}  // namespace

TEST(Navigate, ShortRunIsDeterministicAndJudgedByTheTruth) {
  const fs::path dir = fs::temp_directory_path() / "sylva_test_navigate";
  fs::remove_all(dir);
  navigation::NavigateRequest r;
  r.preset = "ugv-trail";
  r.seed = 5;
  r.map = navigation::MapVariant::Elevation;  // no network: the fastest variant
  r.distance = 6.0;
  r.time_limit_s = 30.0;
  r.out = (dir / "a").string();
  const nlohmann::json a = navigation::run_navigation(r);
  r.out = (dir / "b").string();
  const nlohmann::json b = navigation::run_navigation(r);
  EXPECT_EQ(without_timing(a).dump(), without_timing(b).dump());
  EXPECT_EQ(slurp(dir / "a" / "trajectory.tum"), slurp(dir / "b" / "trajectory.tum"));
  const nlohmann::json& n = a["navigation"];
  EXPECT_NEAR(n["distance_m"].get<double>(), 6.0, 1e-9);
  // It moved (the standstill is 2 s, then up to 28 s of driving) and the truth measured it.
  EXPECT_GT(n["driven_m"].get<double>(), 1.0);
  EXPECT_GT(n["replans"].get<int>(), 0);
  EXPECT_EQ(n["interventions"].get<int>(), n["collisions"].get<int>() + n["stuck"].get<int>());
  EXPECT_TRUE(fs::exists(dir / "a" / "figures" / "navigation.png"));
  EXPECT_TRUE(fs::exists(dir / "a" / "report.html"));
  fs::remove_all(dir);
}

TEST(Navigate, BadOptionsAreErrors) {
  EXPECT_THROW(navigation::parse_map_variant("octomap"), Error);
  navigation::NavigateRequest r;
  r.out = "";
  EXPECT_THROW(navigation::run_navigation(r), Error);
  r.out = (fs::temp_directory_path() / "sylva_test_navigate_bad").string();
  r.preset = "rover";
  EXPECT_THROW(navigation::run_navigation(r), Error);
  r.preset = "ugv-trail";
  r.distance = -1.0;
  EXPECT_THROW(navigation::run_navigation(r), Error);
}
