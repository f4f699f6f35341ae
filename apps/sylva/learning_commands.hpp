#pragma once
// `sylva train`, `sylva classify` and `sylva label-transfer` (issue 5, D4.4 §3): the sparse
// traversability network and its training labels.
#include <string>
#include <vector>

namespace sylva::app {

struct TrainArgs {
  std::vector<std::string> train, val;
  std::string out, config;
  int iterations = 0;  // 0: the config's
  bool resume = false, summary = false, progress = false;
};
int run_train(const TrainArgs& args);

struct ClassifyArgs {
  std::string input, model, out;
  int frames = 0;  // 0: all
  bool progress = false;
};
int run_classify(const ClassifyArgs& args);

// D4.4 §3 label transfer: labels of an aggregated labelled cloud (world frame) onto the raw scans
// of a sequence, moved to the world by their poses, by nearest neighbour within max_distance.
struct LabelTransferArgs {
  std::string cloud, input, out;
  std::string poses = "gt";  // gt or a TUM file of base poses (as sylva map)
  double max_distance = 0.2;
  int frames = 0;  // 0: all
  bool progress = false;
};
int run_label_transfer(const LabelTransferArgs& args);

}  // namespace sylva::app
