#pragma once
// The log-odds of a probability and back: l(p) = log(p / (1 - p)), p(l) = 1 / (1 + exp(-l)),
// D4.4 eq. (18) and (20); the VDB map, the grid's layers (Overcoming Nature eq. 1-3) and the
// score fusion all use these.
#include <cmath>

namespace sylva {

inline double log_odds(double p) { return std::log(p / (1.0 - p)); }
inline double probability(double l) { return 1.0 / (1.0 + std::exp(-l)); }

}  // namespace sylva
