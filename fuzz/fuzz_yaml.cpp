// YAML configs: parse_yaml, then applied to every config struct a user can hand sylva
// (sequence.yaml, the odometry / map / grid sections of --config).
#include "fuzz_util.hpp"
#include "sylva/core/config.hpp"
#include "sylva/grid/config.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/map/config.hpp"
#include "sylva/odometry/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sylva::fuzz::expect_sylva_error_only([&] {
    const sylva::ConfigNode root = sylva::parse_yaml(std::string(sylva::fuzz::bytes(data, size)), "fuzz.yaml");
    sylva::fuzz::expect_sylva_error_only([&] { sylva::io::SequenceMeta m; sylva::apply_config(root, m, "fuzz.yaml"); });
    sylva::fuzz::expect_sylva_error_only([&] { sylva::odometry::OdometryConfig c; sylva::apply_config(root, c, "fuzz.yaml"); });
    sylva::fuzz::expect_sylva_error_only([&] { sylva::map::MapConfig c; sylva::apply_config(root, c, "fuzz.yaml"); });
    sylva::fuzz::expect_sylva_error_only([&] { sylva::grid::GridConfig c; sylva::apply_config(root, c, "fuzz.yaml"); });
  });
  return 0;
}
