#pragma once
// `sylva train` and `sylva classify` (issue 5, D4.4 §3): the sparse traversability network.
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

}  // namespace sylva::app
