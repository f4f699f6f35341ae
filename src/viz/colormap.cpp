#include "sylva/viz/colormap.hpp"

#include <algorithm>
#include <cmath>

#include "sylva/core/classes.hpp"

namespace sylva::viz {

namespace {

using Lut = std::uint8_t[17][3];

// Matplotlib's viridis and magma at t = 0, 1/16, ..., 1 (the 256-entry tables, sRGB); cividis from
// d3-scale-chromatic's fit of matplotlib's cividis. Linear interpolation in between (< 3 units off).
constexpr Lut kViridis = {{68, 1, 84},    {72, 24, 106},  {71, 45, 123},  {66, 64, 134},  {59, 82, 139},  {51, 99, 141},
                          {44, 114, 142}, {38, 130, 142}, {33, 145, 140}, {31, 159, 136}, {39, 173, 129}, {61, 188, 116},
                          {92, 200, 99},  {129, 211, 77}, {170, 220, 50}, {213, 226, 26}, {253, 231, 37}};
constexpr Lut kCividis = {{0, 32, 81},    {1, 43, 101},   {17, 54, 108},  {38, 66, 110},  {60, 77, 110},  {81, 88, 110},
                          {98, 100, 111}, {114, 112, 113}, {127, 124, 117}, {140, 136, 119}, {154, 148, 120}, {169, 161, 119},
                          {187, 175, 113}, {206, 189, 104}, {226, 203, 92}, {243, 218, 79}, {253, 234, 69}};
constexpr Lut kMagma = {{0, 0, 4},       {10, 8, 34},    {29, 17, 71},   {54, 16, 107},  {81, 18, 124},  {106, 28, 129},
                        {131, 38, 129},  {156, 46, 127}, {183, 55, 121}, {207, 64, 112}, {229, 80, 100}, {244, 105, 92},
                        {251, 135, 97},  {254, 165, 113}, {254, 194, 135}, {253, 224, 161}, {252, 253, 191}};

double srgb_to_linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

}  // namespace

Rgb colour(Colormap map, double t) {
  const Lut& lut = map == Colormap::Cividis ? kCividis : map == Colormap::Magma ? kMagma : kViridis;
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 16.0;
  const int i = std::min(int(t), 15);
  const double f = t - i;
  Rgb c{};
  for (int k = 0; k < 3; ++k) c[k] = std::uint8_t(std::lround(lut[i][k] + f * (lut[i + 1][k] - lut[i][k])));
  return c;
}

Rgb class_colour(int class_id) {
  // Categorical, one hue family per meaning: earth browns, vegetation greens, hazards warm.
  static constexpr std::uint8_t pal[kNumClasses][3] = {
      {60, 60, 60},    // unknown
      {166, 124, 82},  // ground
      {184, 222, 92},  // grass
      {60, 160, 70},   // shrub
      {140, 60, 30},   // stem
      {20, 90, 45},    // canopy
      {150, 150, 160}, // rock
      {230, 170, 40},  // deadwood
      {235, 40, 200},  // dynamic
      {120, 180, 255}, // sky
  };
  if (class_id < 0 || class_id >= kNumClasses) return {128, 128, 128};
  return {pal[class_id][0], pal[class_id][1], pal[class_id][2]};
}

double lightness(const Rgb& c) {
  // Relative luminance Y (sRGB primaries, D65), then CIE L*.
  const double y = 0.2126 * srgb_to_linear(c[0] / 255.0) + 0.7152 * srgb_to_linear(c[1] / 255.0) +
                   0.0722 * srgb_to_linear(c[2] / 255.0);
  return y > 216.0 / 24389.0 ? 116.0 * std::cbrt(y) - 16.0 : y * 24389.0 / 27.0;
}

}  // namespace sylva::viz
