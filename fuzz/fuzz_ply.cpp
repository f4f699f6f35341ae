// PLY (ascii, binary little/big endian) from arbitrary bytes.
#include "fuzz_util.hpp"
#include "sylva/io/ply.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sylva::fuzz::expect_sylva_error_only([&] { sylva::io::read_ply_memory(sylva::fuzz::bytes(data, size), "fuzz.ply"); });
  return 0;
}
