#include "sylva/learning/labels.hpp"

#include "sylva/core/classes.hpp"

namespace sylva::learning {

const char* label4_name(int l) {
  static const char* names[] = {"ground", "shrub", "stem", "canopy"};
  return l >= 0 && l < 4 ? names[l] : "ignore";
}

std::uint8_t label4_from_sylva(std::uint16_t c) {
  switch (static_cast<SemanticClass>(c)) {
    case SemanticClass::Ground: return kGround;
    case SemanticClass::Grass:
    case SemanticClass::Shrub: return kShrub;
    case SemanticClass::Stem:
    case SemanticClass::Deadwood: return kStem;
    case SemanticClass::Canopy: return kCanopy;
    default: return kIgnore;
  }
}

}  // namespace sylva::learning
