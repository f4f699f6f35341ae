#pragma once
// Small inline SVG charts for report.html (no script, no external resources).
#include <string>
#include <utility>
#include <vector>

namespace sylva::viz {

struct Bar {
  std::string label;
  double value = 0, whisker = 0;  // e.g. mean and p95; whisker <= 0: none
};

// Horizontal bars with their values, a whisker mark each, and an x axis with round ticks.
std::string svg_bar_chart(const std::vector<Bar>& bars, const std::string& unit, int width = 640);
// A polyline of y over x with round-tick axes and their labels.
std::string svg_line_chart(const std::vector<double>& x, const std::vector<double>& y, const std::string& x_label,
                           const std::string& y_label, int width = 640, int height = 260);
// Text with &, <, >, " escaped for HTML and SVG.
std::string escape_xml(const std::string& s);

}  // namespace sylva::viz
