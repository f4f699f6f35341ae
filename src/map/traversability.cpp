#include "sylva/map/traversability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sylva/core/log_odds.hpp"

namespace sylva::map {

float score_logit(double score, double clamp) { return float(log_odds(std::clamp(score, 1.0 - clamp, clamp))); }

std::vector<float> score_logits(const std::vector<float>& scores, double clamp) {
  std::vector<float> out(scores.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < scores.size(); ++i)
    if (std::isfinite(scores[i])) out[i] = score_logit(scores[i], clamp);
  return out;
}

}  // namespace sylva::map
