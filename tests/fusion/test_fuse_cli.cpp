// `sylva fuse` on the real RELLIS-3D frame: fused.ply holds every input point in input order,
// overlay.png and report.json are written; bad input is one error line and exit code 1.
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sylva/io/cloud_io.hpp"
#include "sylva/io/image.hpp"
#include "sylva_testing.hpp"

namespace {

int run(const std::string& args, std::string* err = nullptr) {
  sylva::testing::TempDir tmp;
  const int rc = std::system((std::string(SYLVA_BINARY) + " " + args + " 2>" + tmp.file("err") + " >/dev/null").c_str());
  if (err) *err = sylva::testing::slurp(tmp.file("err"));
  return WEXITSTATUS(rc);
}

}  // namespace

TEST(FuseCli, RellisFrame) {
  SYLVA_REQUIRE_DATA("rellis3d/000104.bin");
  const std::string r = sylva::testing::data("rellis3d").string();
  sylva::testing::TempDir out;
  const std::string common = " --image " + r + "/frame000104-1581624663_149.jpg --intrinsics " + r +
                             "/camera_info.txt --distortion=-0.134313,-0.025905,0.002181,0.00084,0 --extrinsic " + r +
                             "/transforms.yaml --invert-extrinsic";
  ASSERT_EQ(run("fuse " + r + "/000104.bin" + common + " --labels " + r + "/frame000104-1581624663_149.png --class-map " +
                std::string(SYLVA_SOURCE_DIR) + "/data/classes/rellis3d.yaml --out " + out.file("o")),
            0);
  const sylva::PointCloud in = sylva::io::read_cloud(r + "/000104.bin").cloud;
  const sylva::PointCloud fused = sylva::io::read_cloud(out.file("o/fused.ply")).cloud;
  ASSERT_EQ(fused.size(), in.size());
  for (std::size_t i = 0; i < in.size(); i += 997) EXPECT_NEAR((fused.xyz[i] - in.xyz[i]).norm(), 0.0, 1e-5);
  ASSERT_TRUE(fused.extra("confidence"));
  std::size_t labelled = 0;
  for (std::size_t i = 0; i < fused.size(); ++i) {
    labelled += fused.label[i] != 0;
    EXPECT_EQ(fused.label[i] != 0, fused.extra("confidence")->values[i] > 0.0);
  }
  const auto report = nlohmann::json::parse(sylva::testing::slurp(out.file("o/report.json")));
  EXPECT_EQ(report["fusion"]["projected_points"].get<std::size_t>(), labelled);
  EXPECT_GT(labelled, 5000u);
  EXPECT_TRUE(report["timing_ms"].contains("fusion"));
  EXPECT_EQ(sylva::io::read_png(out.file("o/overlay.png")).width, 1920);

  std::string err;
  EXPECT_EQ(run("fuse " + r + "/000104.bin" + common + " --out " + out.file("p"), &err), 1);  // no --labels
  EXPECT_EQ(err.rfind("sylva: error: ", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(run("fuse " + r + "/000104.bin" + common + " --labels " + r + "/camera_info.txt --out " + out.file("q"), &err), 1);
  EXPECT_EQ(err.rfind("sylva: error: cannot read image", 0), 0u) << err;
}
