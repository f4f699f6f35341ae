// PCD (ascii, binary, binary_compressed LZF) from arbitrary bytes.
#include "fuzz_util.hpp"
#include "sylva/io/pcd.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sylva::fuzz::expect_sylva_error_only([&] { sylva::io::read_pcd_memory(sylva::fuzz::bytes(data, size), "fuzz.pcd"); });
  return 0;
}
