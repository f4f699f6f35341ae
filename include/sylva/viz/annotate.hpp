#pragma once
// What makes a map image readable: a scale bar, a colour bar with tick labels, a legend, and a
// titled figure that lays the panels side by side.
#include <string>
#include <utility>
#include <vector>

#include "sylva/io/image.hpp"
#include "sylva/viz/colormap.hpp"

namespace sylva::viz {

inline constexpr Rgb kFigureBackground{24, 24, 28}, kFigureText{235, 235, 235};

// A "round" length (1, 2 or 5 times a power of ten) of at most max_m.
double nice_length(double max_m);
// Tick values of [lo, hi] at a round step, about `count` of them.
std::vector<double> nice_ticks(double lo, double hi, int count = 5);
// The shortest of "%.0f", "%.1f", ... that tells the ticks apart (step: the tick spacing).
std::string tick_label(double v, double step);

// White bar with a black outline at the bottom-left of the image, about a fifth of its width, and
// its length ("5 m") above it.
void draw_scale_bar(io::Image8& im, double metres_per_pixel);
// A vertical colour bar `height` pixels tall with ticks and labels on its right, and the label on top.
io::Image8 colour_bar(Colormap map, double lo, double hi, const std::string& label, int height);
// One row per entry: a filled swatch and its name.
io::Image8 legend(const std::vector<std::pair<std::string, Rgb>>& entries);
// The title over the panels, laid left to right, top-aligned, on the figure background.
io::Image8 compose(const std::string& title, const std::vector<io::Image8>& panels);

}  // namespace sylva::viz
