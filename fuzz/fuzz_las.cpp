// LAS 1.0-1.4 (formats 0-3, 6-8, extra-bytes VLR) from arbitrary bytes.
#include "fuzz_util.hpp"
#include "sylva/io/las.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sylva::fuzz::expect_sylva_error_only([&] { sylva::io::read_las_memory(sylva::fuzz::bytes(data, size), "fuzz.las"); });
  return 0;
}
