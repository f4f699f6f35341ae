# SYLVA_FUZZ (issue 12): libFuzzer targets in fuzz/, clang only. Every library is built with
# -fsanitize=fuzzer-no-link (coverage counters) so the fuzzers see the readers' branches; with
# SYLVA_SANITIZE the same build also runs the unit tests under ASan + UBSan (make test).
option(SYLVA_FUZZ "Build the libFuzzer targets in fuzz/ (clang; use with SYLVA_SANITIZE)" OFF)
if(SYLVA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SYLVA_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
