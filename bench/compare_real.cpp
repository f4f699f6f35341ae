// Side by side: a simulated scan (sylva sequence) and the real RELLIS-3D OS1-64 scan.
// Prints a Markdown table for docs/RESULTS.md (issue 3):
//   build/bench/sylva_compare_real SEQ_DIR [RELLIS_DIR] [SCAN_INDEX]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "sylva/core/classes.hpp"
#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/image.hpp"
#include "sylva/io/kitti.hpp"
#include "sylva/io/ply.hpp"
#include "sylva/io/sequence.hpp"

using namespace sylva;
namespace fs = std::filesystem;

namespace {

struct ScanStats {
  std::size_t slots = 0, returns = 0;
  std::vector<double> range_bins;  // fraction of returns per bin
  double median_range = 0.0;
  int rings = 0;
};

const double kBins[] = {0, 2, 5, 10, 20, 40, 1e9};
const char* kBinNames[] = {"0-2 m", "2-5 m", "5-10 m", "10-20 m", "20-40 m", "> 40 m"};

ScanStats stats(const PointCloud& c, std::size_t slots) {
  ScanStats s;
  s.slots = slots;
  std::vector<double> ranges;
  for (const auto& p : c.xyz)
    if (p.allFinite() && p.norm() > 1e-6) ranges.push_back(p.norm());
  s.returns = ranges.size();
  s.range_bins.assign(6, 0.0);
  for (double r : ranges)
    for (int b = 0; b < 6; ++b)
      if (r >= kBins[b] && r < kBins[b + 1]) s.range_bins[b] += 1.0 / double(ranges.size());
  std::sort(ranges.begin(), ranges.end());
  s.median_range = ranges.empty() ? 0.0 : ranges[ranges.size() / 2];
  int max_ring = -1;
  for (auto r : c.ring) max_ring = std::max<int>(max_ring, r);
  s.rings = max_ring + 1;
  return s;
}

std::map<int, int> load_mapping(const std::string& path) {
  const ConfigNode root = parse_yaml_file(path);
  std::map<int, int> m;
  for (const auto& [k, v] : root.map)
    if (k == "to_sylva")
      for (const auto& [from, to] : v.map) m[std::stoi(from)] = std::stoi(to.scalar);
  return m;
}

// Class proportions of RELLIS-3D's dataset-wide LiDAR label counts ("content" in rellis_classes.yaml).
std::map<int, double> rellis_content(const std::string& path, const std::map<int, int>& to_sylva) {
  const ConfigNode root = parse_yaml_file(path);
  std::map<int, double> counts;
  double total = 0;
  for (const auto& [k, v] : root.map)
    if (k == "content")
      for (const auto& [id, n] : v.map) {
        const double c = std::stod(n.scalar);
        counts[to_sylva.count(std::stoi(id)) ? to_sylva.at(std::stoi(id)) : 0] += c;
        total += c;
      }
  for (auto& [k, v] : counts) v /= total;
  return counts;
}

template <class It>
std::map<int, double> proportions(It begin, It end, const std::map<int, int>* mapping = nullptr) {
  std::map<int, double> p;
  double n = 0;
  for (auto it = begin; it != end; ++it, ++n) {
    const int id = *it;
    ++p[mapping ? (mapping->count(id) ? mapping->at(id) : 0) : id];
  }
  for (auto& [k, v] : p) v /= std::max(n, 1.0);
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SEQ_DIR [RELLIS_DIR] [SCAN_INDEX]\n", argv[0]);
    return 2;
  }
  try {
    const std::string seq = argv[1];
    const std::string rellis = argc > 2 ? argv[2] : std::string(SYLVA_SHARED_DATA) + "/rellis3d";
    const io::SequenceMeta meta = io::read_sequence_meta(seq);
    const int k = argc > 3 ? std::stoi(argv[3]) : meta.frames - 1;
    const PointCloud sim = io::read_sequence_scan(seq, k).cloud;
    const ScanStats s = stats(sim, std::size_t(meta.lidar.rings) * std::max(meta.lidar.columns, 1));
    const PointCloud real = io::read_ply(rellis + "/frame000104-1581624663_170.ply").cloud;
    const ScanStats r = stats(real, real.size());
    const auto mapping = load_mapping(std::string(SYLVA_SOURCE_DIR) + "/data/classes/rellis3d.yaml");

    std::printf("| | simulated %s (%s, seed %llu, scan %d) | real RELLIS-3D 000104 (OS1-64) |\n|---|---|---|\n",
                meta.lidar.model.c_str(), meta.preset.c_str(), (unsigned long long)meta.seed, k);
    std::printf("| beam slots per scan | %zu | %zu |\n", s.slots, r.slots);
    std::printf("| returns per scan | %zu | %zu |\n", s.returns, r.returns);
    std::printf("| no-return fraction | %.3f | %.3f |\n", 1.0 - double(s.returns) / s.slots,
                1.0 - double(r.returns) / r.slots);
    std::printf("| rings with returns | %d | %d |\n", s.rings, r.rings);
    std::printf("| median range | %.2f m | %.2f m |\n", s.median_range, r.median_range);
    for (int b = 0; b < 6; ++b)
      std::printf("| returns at %s | %.3f | %.3f |\n", kBinNames[b], s.range_bins[b], r.range_bins[b]);

    // Point labels: the simulated scan vs RELLIS-3D's dataset-wide LiDAR label proportions.
    const auto sim_labels = proportions(sim.label.begin(), sim.label.end());
    const auto real_labels = rellis_content(rellis + "/rellis_classes.yaml", mapping);
    std::printf("\n| LiDAR point labels | simulated scan | RELLIS-3D (whole dataset, `content`) |\n|---|---|---|\n");
    for (int c = 0; c < kNumClasses; ++c) {
      const double a = sim_labels.count(c) ? sim_labels.at(c) : 0.0, b = real_labels.count(c) ? real_labels.at(c) : 0.0;
      if (a > 0 || b > 0) std::printf("| %s | %.3f | %.3f |\n", class_name(std::uint16_t(c)), a, b);
    }
    // Camera class images: simulated frame vs the RELLIS-3D human label image.
    const std::string sim_label_png = io::sequence_image_path(seq, k, true);
    if (fs::exists(sim_label_png)) {
      const io::Image8 a = io::read_png(sim_label_png);
      const io::Image8 b = io::read_png(rellis + "/frame000104-1581624663_149.png");
      const auto pa = proportions(a.data.begin(), a.data.end());
      const auto pb = proportions(b.data.begin(), b.data.end(), &mapping);
      std::printf("\n| camera label pixels | simulated frame | RELLIS-3D 000104 label image |\n|---|---|---|\n");
      for (int c = 0; c < kNumClasses; ++c) {
        const double x = pa.count(c) ? pa.at(c) : 0.0, y = pb.count(c) ? pb.at(c) : 0.0;
        if (x > 0 || y > 0) std::printf("| %s | %.3f | %.3f |\n", class_name(std::uint16_t(c)), x, y);
      }
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "sylva: error: %s\n", e.message().c_str());
    return 1;
  }
  return 0;
}
