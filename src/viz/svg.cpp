#include "sylva/viz/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "sylva/viz/annotate.hpp"

namespace sylva::viz {

namespace {
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}
constexpr const char* kAxis = R"( stroke="#888" stroke-width="1")";
}  // namespace

std::string escape_xml(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string svg_bar_chart(const std::vector<Bar>& bars, const std::string& unit, int width) {
  const int left = 110, right = 70, row = 24, top = 10, axis_h = 36;
  const int height = top + int(bars.size()) * row + axis_h;
  double vmax = 0;
  for (const Bar& b : bars) vmax = std::max({vmax, b.value, b.whisker});
  if (!(vmax > 0)) vmax = 1;
  const std::vector<double> ticks = nice_ticks(0.0, vmax);
  const double xmax = std::max(vmax, ticks.back());
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1;
  auto X = [&](double v) { return left + v / xmax * (width - left - right); };
  std::ostringstream s;
  s << R"(<svg xmlns="http://www.w3.org/2000/svg" width=")" << width << R"(" height=")" << height
    << R"(" font-family="sans-serif" font-size="12">)";
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const double y = top + i * row;
    s << R"(<text x=")" << left - 6 << R"(" y=")" << num(y + 15) << R"(" text-anchor="end">)" << escape_xml(bars[i].label) << "</text>";
    s << R"(<rect x=")" << left << R"(" y=")" << num(y + 4) << R"(" width=")" << num(X(bars[i].value) - left)
      << R"(" height="14" fill="#3b528b"/>)";
    if (bars[i].whisker > 0)
      s << R"(<line x1=")" << num(X(bars[i].whisker)) << R"(" x2=")" << num(X(bars[i].whisker)) << R"(" y1=")" << num(y + 2)
        << R"(" y2=")" << num(y + 20) << R"(" stroke="#d44" stroke-width="2"/>)";
    s << R"(<text x=")" << num(std::max(X(bars[i].value), X(bars[i].whisker)) + 4) << R"(" y=")" << num(y + 15) << R"(">)"
      << tick_label(bars[i].value, 0.1) << "</text>";
  }
  const double ya = top + bars.size() * row + 4;
  s << R"(<line x1=")" << left << R"(" x2=")" << num(X(xmax)) << R"(" y1=")" << num(ya) << R"(" y2=")" << num(ya) << "\"" << kAxis << "/>";
  for (double t : ticks)
    s << R"(<line x1=")" << num(X(t)) << R"(" x2=")" << num(X(t)) << R"(" y1=")" << num(ya) << R"(" y2=")" << num(ya + 4) << "\""
      << kAxis << R"(/><text x=")" << num(X(t)) << R"(" y=")" << num(ya + 16) << R"(" text-anchor="middle">)" << tick_label(t, step)
      << "</text>";
  s << R"(<text x=")" << num(X(xmax)) << R"(" y=")" << num(ya + 30) << R"(" text-anchor="end">)" << escape_xml(unit) << "</text></svg>";
  return s.str();
}

std::string svg_line_chart(const std::vector<double>& x, const std::vector<double>& y, const std::string& x_label,
                           const std::string& y_label, int width, int height) {
  const int left = 60, right = 20, top = 14, bottom = 40;
  const std::size_t n = std::min(x.size(), y.size());
  double x1 = 0, y1 = 0;
  for (std::size_t i = 0; i < n; ++i) x1 = std::max(x1, x[i]), y1 = std::max(y1, y[i]);
  const std::vector<double> xt = nice_ticks(0.0, x1 > 0 ? x1 : 1.0), yt = nice_ticks(0.0, y1 > 0 ? y1 : 1.0);
  x1 = std::max(x1, xt.back()), y1 = std::max(y1, yt.back());
  auto X = [&](double v) { return left + v / x1 * (width - left - right); };
  auto Y = [&](double v) { return height - bottom - v / y1 * (height - top - bottom); };
  std::ostringstream s;
  s << R"(<svg xmlns="http://www.w3.org/2000/svg" width=")" << width << R"(" height=")" << height
    << R"(" font-family="sans-serif" font-size="12">)";
  const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1, ys = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double t : xt)
    s << R"(<line x1=")" << num(X(t)) << R"(" x2=")" << num(X(t)) << R"(" y1=")" << top << R"(" y2=")" << height - bottom
      << R"(" stroke="#eee"/><text x=")" << num(X(t)) << R"(" y=")" << height - bottom + 16 << R"(" text-anchor="middle">)"
      << tick_label(t, xs) << "</text>";
  for (double t : yt)
    s << R"(<line x1=")" << left << R"(" x2=")" << width - right << R"(" y1=")" << num(Y(t)) << R"(" y2=")" << num(Y(t))
      << R"(" stroke="#eee"/><text x=")" << left - 6 << R"(" y=")" << num(Y(t) + 4) << R"(" text-anchor="end">)"
      << tick_label(t, ys) << "</text>";
  s << R"(<line x1=")" << left << R"(" x2=")" << width - right << R"(" y1=")" << height - bottom << R"(" y2=")" << height - bottom
    << "\"" << kAxis << R"(/><line x1=")" << left << R"(" x2=")" << left << R"(" y1=")" << top << R"(" y2=")" << height - bottom
    << "\"" << kAxis << "/>";
  s << R"(<polyline fill="none" stroke="#d44" stroke-width="2" points=")";
  for (std::size_t i = 0; i < n; ++i) s << num(X(x[i])) << "," << num(Y(y[i])) << " ";
  s << R"("/><text x=")" << (left + width - right) / 2 << R"(" y=")" << height - 6 << R"(" text-anchor="middle">)"
    << escape_xml(x_label) << R"(</text><text x="14" y=")" << (top + height - bottom) / 2 << R"X(" transform="rotate(-90 14 )X"
    << (top + height - bottom) / 2 << R"X()" text-anchor="middle">)X" << escape_xml(y_label) << "</text></svg>";
  return s.str();
}

}  // namespace sylva::viz
