// KITTI .bin scans, SemanticKITTI .label files and calib.txt from arbitrary bytes.
#include "fuzz_util.hpp"
#include "sylva/io/kitti.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view b = sylva::fuzz::bytes(data, size);
  sylva::fuzz::expect_sylva_error_only([&] { sylva::io::read_kitti_bin_memory(b, "fuzz.bin"); });
  sylva::fuzz::expect_sylva_error_only([&] { sylva::io::read_semantic_kitti_labels_memory(b, "fuzz.label"); });
  sylva::fuzz::expect_sylva_error_only([&] { sylva::io::parse_kitti_calib(b, "calib.txt").tr(); });
  return 0;
}
