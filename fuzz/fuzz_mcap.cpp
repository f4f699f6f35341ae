// MCAP: summary or linear scan, chunks (zstd / lz4 / none), every message read.
#include "fuzz_util.hpp"
#include "sylva/ros/mcap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sylva::fuzz::expect_sylva_error_only([&] {
    const sylva::ros::McapReader reader(std::string(sylva::fuzz::bytes(data, size)), "fuzz.mcap");
    std::size_t n = 0;
    reader.read_messages({}, [&](const sylva::ros::McapChannel&, const sylva::ros::McapMessage& m) { n += m.data.size(); });
  });
  return 0;
}
