#pragma once
// Perceptually uniform colour maps (matplotlib's viridis, cividis, magma: lightness rises
// monotonically, readable by colour-blind viewers and in grey) and a categorical palette for the
// sylva classes. Viridis is the traversability colour of D4.4 Fig. 1.
#include <array>
#include <cstdint>

namespace sylva::viz {

using Rgb = std::array<std::uint8_t, 3>;

enum class Colormap { Viridis, Cividis, Magma };

// Colour of t in [0, 1] (clamped; NaN -> 0).
Rgb colour(Colormap map, double t);

// Fixed colour per sylva class id (0 unknown .. 9 sky, docs/formats.md); ids beyond: grey.
Rgb class_colour(int class_id);

// CIE L* (0..100) of an sRGB colour, D65: what "perceptually uniform" is checked against.
double lightness(const Rgb& c);

}  // namespace sylva::viz
