// End to end in a real browser (issue 11): Debian's headless chromium, driven by playwright-core
// (tests/viz/js/browser.mjs), loads `sylva view` on a short run; the WebGL canvas must show the
// map (non-background pixels), each layer toggle must change the rendering, and the server must
// stop cleanly on SIGINT. Screenshots stay in the test's temp dir (SYLVA_KEEP_SHOTS=DIR copies them).
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sylva/io/image.hpp"
#include "viz_run.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using sylva::testing::slurp;

TEST(VizBrowser, ViewerRendersAndLayersToggle) {
  const fs::path js = SYLVA_VIZ_JS_DIR;
  if (!fs::exists("/usr/bin/chromium"))
    GTEST_SKIP() << "chromium not installed (/usr/bin/chromium; scripts/install-deps.sh installs it)";
  if (!fs::exists(js / "node_modules/playwright-core") || std::system("node --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "playwright-core not installed in " << js << " (npm/node unavailable; see viz_js_setup)";
  const std::string& out = sylva::testing::viz_run_output();
  sylva::testing::TempDir dir;
  const std::string cmd = "cd '" + js.string() + "' && node browser.mjs '" SYLVA_BINARY "' '" + out + "' '" + dir.path().string() +
                          "' >'" + dir.file("result.json") + "' 2>'" + dir.file("err") + "'";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd << "\n" << slurp(dir.file("err"));
  const json r = json::parse(slurp(dir.file("result.json")));
  EXPECT_EQ(r["ready"], "1") << r["status"];
  EXPECT_TRUE(r["errors"].empty()) << r["errors"].dump();
  const double pixels = r["initial"]["pixels"].get<double>();
  EXPECT_GT(r["initial"]["lit"].get<double>(), 0.02 * pixels);  // the map drawn (a blank canvas: 0)
  EXPECT_LT(r["points_off"]["lit"].get<double>(), r["initial"]["lit"].get<double>());  // points hidden
  EXPECT_LT(r["grid_off"]["lit"].get<double>(), r["points_off"]["lit"].get<double>());  // and the height field
  EXPECT_GT(r["grid_off"]["lit"].get<double>(), 0.0);  // the trajectory lines remain
  EXPECT_NE(r["points_on"]["sum"], r["grid_off"]["sum"]);
  EXPECT_NE(r["height_colours"]["sum"], r["points_on"]["sum"]);  // colour by height differs
  for (const auto& t : r["toggles"]) EXPECT_FALSE(t["disabled"].get<bool>()) << t["id"];  // every layer present
  EXPECT_EQ(r["server_exit"], 0) << r["server_log"];
  const sylva::io::Image8 shot = sylva::io::read_png(dir.file("viewer.png"));
  EXPECT_EQ(shot.width, 1000);
  if (const char* keep = std::getenv("SYLVA_KEEP_SHOTS"))
    for (const char* f : {"viewer.png", "viewer_trajectory_only.png", "viewer_height.png"})
      fs::copy_file(dir.file(f), fs::path(keep) / f, fs::copy_options::overwrite_existing);
}
