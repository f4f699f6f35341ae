#pragma once
// The ground-truth class ids every sylva file stores (ARCHITECTURE.md, "Ground-truth classes").
#include <cstdint>
#include <optional>

namespace sylva {

enum class SemanticClass : std::uint16_t {
  Unknown = 0,
  Ground = 1,
  Grass = 2,     // low vegetation a robot drives through
  Shrub = 3,
  Stem = 4,      // trunks, and branches below robot height
  Canopy = 5,    // crowns and high branches
  Rock = 6,
  Deadwood = 7,  // fallen logs
  Dynamic = 8,   // a walking person
  Sky = 9,       // camera only
};
constexpr int kNumClasses = 10;

constexpr std::uint16_t id(SemanticClass c) { return static_cast<std::uint16_t>(c); }
// "unknown", "ground", ... ; "invalid" for ids >= kNumClasses.
const char* class_name(std::uint16_t id);

// The traversability target of a class (D4.4 §3, ARCHITECTURE.md): ground 1.0, grass and shrub 0.8
// (low vegetation a robot pushes through), stem, canopy, rock, deadwood and dynamic 0.0; nothing for
// unknown and sky. What the network is trained towards and what `--scores labels` fuses.
std::optional<float> traversability_target(std::uint16_t id);

}  // namespace sylva
