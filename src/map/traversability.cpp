#include "sylva/map/traversability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sylva/core/classes.hpp"
#include "sylva/map/config.hpp"

namespace sylva::map {

std::optional<double> class_score(std::uint16_t label) {
  switch (SemanticClass(label)) {
    case SemanticClass::Ground: return 1.0;
    case SemanticClass::Grass:
    case SemanticClass::Shrub: return 0.8;
    case SemanticClass::Stem:
    case SemanticClass::Canopy:
    case SemanticClass::Rock:
    case SemanticClass::Deadwood:
    case SemanticClass::Dynamic: return 0.0;
    default: return std::nullopt;
  }
}

float score_logit(double score, double clamp) {
  return float(logodds(std::clamp(score, 1.0 - clamp, clamp)));
}

std::vector<float> logits_from_labels(const std::vector<std::uint16_t>& labels, double clamp) {
  std::vector<float> out(labels.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (const auto s = class_score(labels[i])) out[i] = score_logit(*s, clamp);
  return out;
}

}  // namespace sylva::map
