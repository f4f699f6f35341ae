#include <gtest/gtest.h>

#include "sylva/core/config.hpp"
#include "sylva_testing.hpp"

using namespace sylva;

namespace {

struct IcpSection {
  double max_distance = 3.0;
  int max_iterations = 500;
  bool robust_kernel = true;
  template <class V>
  void visit(V& v) {
    v("max_distance", max_distance);
    v("max_iterations", max_iterations);
    v("robust_kernel", robust_kernel);
  }
};

struct TestConfig {
  double voxel_size = 0.5;
  std::uint16_t rings = 64;
  std::string name = "default";
  std::vector<double> ranges = {1.0, 2.0};
  std::array<double, 3> gravity = {0.0, 0.0, -9.81};
  IcpSection icp;
  template <class V>
  void visit(V& v) {
    v("voxel_size", voxel_size);
    v("rings", rings);
    v("name", name);
    v("ranges", ranges);
    v("gravity", gravity);
    v("icp", icp);
  }
};

TestConfig parse(const std::string& yaml) {
  TestConfig c;
  apply_config(parse_yaml(yaml, "test.yaml"), c, "test.yaml");
  return c;
}

std::string error_of(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const Error& e) {
    return e.message();
  }
  return "no error";
}

}  // namespace

TEST(Config, DefaultsWhenEmpty) {
  const TestConfig c = parse("");
  EXPECT_DOUBLE_EQ(c.voxel_size, 0.5);
  EXPECT_EQ(c.icp.max_iterations, 500);
  EXPECT_EQ(c.name, "default");
}

TEST(Config, OverridesOnlyGivenKeys) {
  const TestConfig c = parse(
      "voxel_size: 0.25\n"
      "ranges: [0.5, 60]\n"
      "gravity: [0, 0, -9.8]\n"
      "icp:\n"
      "  max_iterations: 20\n"
      "  robust_kernel: false\n");
  EXPECT_DOUBLE_EQ(c.voxel_size, 0.25);
  EXPECT_EQ(c.ranges, (std::vector<double>{0.5, 60.0}));
  EXPECT_DOUBLE_EQ(c.gravity[2], -9.8);
  EXPECT_EQ(c.icp.max_iterations, 20);
  EXPECT_FALSE(c.icp.robust_kernel);
  EXPECT_DOUBLE_EQ(c.icp.max_distance, 3.0);
  EXPECT_EQ(c.rings, 64);
}

TEST(Config, UnknownKeysAreErrorsNamingTheKey) {
  EXPECT_EQ(error_of("voxel_sise: 1\n"), "config: unknown key 'voxel_sise' (test.yaml:1)");
  EXPECT_EQ(error_of("icp:\n  max_iteration: 3\n"), "config: unknown key 'icp.max_iteration' (test.yaml:2)");
}

TEST(Config, TypeErrorsNameKeyAndLine) {
  EXPECT_EQ(error_of("voxel_size: fast\n"), "config: 'voxel_size' expects a number, got 'fast' (test.yaml:1)");
  EXPECT_EQ(error_of("icp:\n  max_iterations: 2.5\n"),
            "config: 'icp.max_iterations' expects an integer, got '2.5' (test.yaml:2)");
  EXPECT_EQ(error_of("rings: 70000\n"), "config: 'rings' is out of range (test.yaml:1)");
  EXPECT_EQ(error_of("icp: 3\n"), "config: 'icp' must be a map of settings (test.yaml:1)");
  EXPECT_EQ(error_of("gravity: [1, 2]\n"), "config: 'gravity' must be a list of 3 values (test.yaml:1)");
  EXPECT_EQ(error_of("icp:\n  robust_kernel: maybe\n"),
            "config: 'icp.robust_kernel' expects true or false, got 'maybe' (test.yaml:2)");
  EXPECT_EQ(error_of("- 1\n- 2\n"), "config: the config must be a map of settings (test.yaml:1)");
}

TEST(Config, BadYamlAndDuplicates) {
  EXPECT_NE(error_of("voxel_size: [1, 2\n").find("invalid YAML"), std::string::npos);
  EXPECT_EQ(error_of("voxel_size: 1\nvoxel_size: 2\n"), "duplicate config key 'voxel_size' (test.yaml:2)");
}

TEST(Config, LoadsFileAndReportsMissingFile) {
  sylva::testing::TempDir dir;
  sylva::testing::spit(dir.file("c.yaml"), "name: forest\nicp: {max_distance: 1.5}\n");
  const auto c = load_config<TestConfig>(dir.file("c.yaml"));
  EXPECT_EQ(c.name, "forest");
  EXPECT_DOUBLE_EQ(c.icp.max_distance, 1.5);
  EXPECT_THROW(load_config<TestConfig>(dir.file("missing.yaml")), Error);
}

TEST(Config, ToYamlRoundTrips) {
  TestConfig c;
  c.voxel_size = 0.1 + 0.2;  // not exactly representable in short decimal
  c.name = "say \"hi\"";
  c.ranges = {0.5, 1e-9, 3.0};
  c.icp.robust_kernel = false;
  c.icp.max_iterations = 7;
  const std::string yaml = to_yaml(c);
  EXPECT_NE(yaml.find("icp:\n  max_distance: 3.0\n"), std::string::npos) << yaml;
  const TestConfig r = parse(yaml);
  EXPECT_EQ(r.voxel_size, c.voxel_size);
  EXPECT_EQ(r.name, c.name);
  EXPECT_EQ(r.ranges, c.ranges);
  EXPECT_EQ(r.gravity, c.gravity);
  EXPECT_FALSE(r.icp.robust_kernel);
  EXPECT_EQ(r.icp.max_iterations, 7);
}
