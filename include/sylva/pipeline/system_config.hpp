#pragma once
// One config tree for the whole system: every command reads the same YAML (a file written for
// `sylva run` works for `sylva grid`), one section per module, keys as the module's struct names
// them; `sylva config` prints the defaults. Keys missing keep their defaults; an unknown key is an
// error naming it (core/config.hpp).
#include <string>

#include "sylva/fusion/fusion.hpp"
#include "sylva/fusion/segmentation.hpp"
#include "sylva/grid/config.hpp"
#include "sylva/learning/config.hpp"
#include "sylva/map/config.hpp"
#include "sylva/odometry/config.hpp"
#include "sylva/pipeline/runner.hpp"

namespace sylva::pipeline {

struct SystemConfig {
  odometry::OdometryConfig odometry;           // D4.4 §2
  learning::NetConfig network;                 // D4.4 §3: a new model's shape (a trained model carries its own)
  learning::TrainConfig train;                 // sylva train
  map::MapConfig map;                          // D4.4 §4
  fusion::FusionConfig fusion;                 // Overcoming Nature §IV-A
  fusion::SegmentationConfig segmentation;     // Overcoming Nature §III, §V-B
  grid::GridConfig grid;                       // Overcoming Nature §IV-B..F
  RunnerConfig runner;
  template <class V>
  void visit(V& v) {
    v("odometry", odometry); v("network", network); v("train", train); v("map", map); v("fusion", fusion);
    v("segmentation", segmentation); v("grid", grid); v("runner", runner);
  }
};

// Defaults overridden by the file (empty path: the defaults), then validate()d. Throws sylva::Error
// naming the key and file:line.
SystemConfig load_system_config(const std::string& path);
// Throws sylva::Error naming the first key whose value cannot work ("map.voxel_size").
void validate(const SystemConfig& config);
// The full default YAML (`sylva config`), which load_system_config reads back to the defaults.
std::string default_config_yaml();

}  // namespace sylva::pipeline
