#pragma once
// Timing statistics and memory figures every report.json carries (ARCHITECTURE.md "report.json").
#include <sys/resource.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include <nlohmann/json.hpp>

namespace sylva::eval {

// {"mean", "p50", "p95", "max"} of durations in ms; {} when there are none.
inline nlohmann::json stats_ms(std::vector<double> v) {
  if (v.empty()) return nlohmann::json::object();
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  auto pct = [&](double p) { return v[std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5))]; };
  return {{"mean", sum / double(v.size())}, {"p50", pct(0.5)}, {"p95", pct(0.95)}, {"max", v.back()}};
}

inline double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

// Resident set size now (MB), from /proc/self/statm; 0 where it cannot be read.
inline double current_rss_mb() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0.0;
  long pages = 0, resident = 0;
  const int n = std::fscanf(f, "%ld %ld", &pages, &resident);
  std::fclose(f);
  return n == 2 ? double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0) : 0.0;
}

}  // namespace sylva::eval
