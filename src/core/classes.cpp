#include "sylva/core/classes.hpp"

namespace sylva {

const char* class_name(std::uint16_t id) {
  static const char* names[kNumClasses] = {"unknown", "ground", "grass",    "shrub",   "stem",
                                           "canopy",  "rock",   "deadwood", "dynamic", "sky"};
  return id < kNumClasses ? names[id] : "invalid";
}

}  // namespace sylva
