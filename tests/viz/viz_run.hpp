#pragma once
// One short simulated `sylva run` shared by the viz CLI and browser tests (a moving platform, few frames).
#include <string>

#include "sylva_testing.hpp"

namespace sylva::testing {

inline const std::string& viz_run_output() {
  static TempDir dir;
  static const std::string out = [] {
    const std::string seq = dir.file("seq"), o = dir.file("out");
    EXPECT_EQ(sylva_cli("simulate --preset ugv-trail --frames 10 --seed 5 --out " + seq, dir), 0) << slurp(dir.file("log"));
    EXPECT_EQ(sylva_cli("run " + seq + " --out " + o + " --scores labels", dir), 0) << slurp(dir.file("log"));
    return o;
  }();
  return out;
}

}  // namespace sylva::testing
