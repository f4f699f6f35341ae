// Ouster sensor metadata JSON (flat firmware 2.x and nested sensor_info layouts).
#include "fuzz_util.hpp"
#include "sylva/ros/ouster.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const sylva::fuzz::TempFile file(sylva::fuzz::bytes(data, size), ".json");
  sylva::fuzz::expect_sylva_error_only([&] { sylva::ros::read_ouster_metadata(file.path()); });
  return 0;
}
