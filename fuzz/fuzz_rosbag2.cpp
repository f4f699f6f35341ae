// rosbag2 sqlite3 storage (.db3): topics, time range and every message.
#include "fuzz_util.hpp"
#include "sylva/ros/rosbag2_sqlite.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const sylva::fuzz::TempFile file(sylva::fuzz::bytes(data, size), ".db3");
  sylva::fuzz::expect_sylva_error_only([&] {
    const sylva::ros::SqliteBag bag(file.path());
    std::size_t n = 0;
    bag.read({}, [&](const sylva::ros::BagMessage& m) { n += m.data.size(); });
    (void)bag.storage();
  });
  return 0;
}
