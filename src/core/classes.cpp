#include "sylva/core/classes.hpp"

namespace sylva {

const char* class_name(std::uint16_t id) {
  static const char* names[kNumClasses] = {"unknown", "ground", "grass",    "shrub",   "stem",
                                           "canopy",  "rock",   "deadwood", "dynamic", "sky"};
  return id < kNumClasses ? names[id] : "invalid";
}

std::optional<float> traversability_target(std::uint16_t id) {
  switch (SemanticClass(id)) {
    case SemanticClass::Ground: return 1.0f;
    case SemanticClass::Grass:
    case SemanticClass::Shrub: return 0.8f;
    case SemanticClass::Stem:
    case SemanticClass::Canopy:
    case SemanticClass::Rock:
    case SemanticClass::Deadwood:
    case SemanticClass::Dynamic: return 0.0f;
    default: return std::nullopt;
  }
}

}  // namespace sylva
