// The line-based text formats: TUM and KITTI trajectories, KITTI times, the sequence's imu.csv.
#include "fuzz_util.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view b = sylva::fuzz::bytes(data, size);
  sylva::fuzz::expect_sylva_error_only([&] { sylva::io::parse_tum(b, "fuzz.tum"); });
  sylva::fuzz::expect_sylva_error_only([&] { sylva::io::parse_kitti_poses(b, "fuzz.txt"); });
  const sylva::fuzz::TempFile file(b, ".csv");
  sylva::fuzz::expect_sylva_error_only([&] { sylva::io::read_imu_csv(file.path()); });
  sylva::fuzz::expect_sylva_error_only([&] { sylva::io::read_kitti_times(file.path()); });
  return 0;
}
