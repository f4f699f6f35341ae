#pragma once
// Per-point traversability scores as the map fuses them (D4.4 §4.1, eq. 17).
#include <vector>

namespace sylva::map {

// logit = log(s / (1 - s)) with s clamped to [1 - clamp, clamp] (MapConfig::score_clamp), so that a
// score of 0 or 1 stays finite.
float score_logit(double score, double clamp);

// One logit per score; NaN (no score) stays NaN: the point is not fused.
std::vector<float> score_logits(const std::vector<float>& scores, double clamp);

}  // namespace sylva::map
