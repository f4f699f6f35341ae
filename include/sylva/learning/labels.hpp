#pragma once
// Class mappings of the traversability network (D4.4 §3, §5.2), torch-free.
#include <cstdint>
#include <optional>

#include "sylva/core/classes.hpp"  // traversability_target

namespace sylva::learning {

enum Label4 : std::uint8_t { kGround = 0, kShrub = 1, kStem = 2, kCanopy = 3, kIgnore = 255 };
const char* label4_name(int l);  // "ground", "shrub", "stem", "canopy"

// sylva SemanticClass -> 4 classes: ground -> ground; grass, shrub -> shrub (both 0.8 targets);
// stem, deadwood (fallen logs) -> stem; canopy -> canopy; rock, dynamic, unknown, sky -> ignored.
std::uint8_t label4_from_sylva(std::uint16_t sylva_class);
// Other datasets map to sylva classes first (data/classes/*.yaml, core/class_map.hpp).

}  // namespace sylva::learning
