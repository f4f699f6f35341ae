#pragma once
// Per-point traversability scores and logits (D4.4 §3, §4.1).
#include <cstdint>
#include <optional>
#include <vector>

namespace sylva::map {

// The training target of a ground-truth class (D4.4 §3, docs/ARCHITECTURE.md): ground 1.0,
// grass and shrub 0.8, stem, canopy, rock, deadwood and dynamic 0.0; nullopt for unknown/sky.
std::optional<double> class_score(std::uint16_t label);

// logit = log(s / (1 - s)) with s clamped to [1 - clamp, clamp] (MapConfig::score_clamp).
float score_logit(double score, double clamp);

// One logit per point from its class (NaN where the class has no score: not fused).
std::vector<float> logits_from_labels(const std::vector<std::uint16_t>& labels, double clamp);

}  // namespace sylva::map
