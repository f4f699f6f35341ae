#include "sylva/viz/annotate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sylva/viz/draw.hpp"

namespace sylva::viz {

namespace {
constexpr int kPad = 10, kLine = kGlyphH + 5;
}  // namespace

double nice_length(double max_m) {
  if (!(max_m > 0) || !std::isfinite(max_m)) return 0.0;
  const double p = std::pow(10.0, std::floor(std::log10(max_m)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= max_m) return m * p;
  return p;
}

std::vector<double> nice_ticks(double lo, double hi, int count) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  const double raw = (hi - lo) / std::max(count - 1, 1);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  double step = p;  // the round step nearest to the raw one
  for (double m : {2.0, 5.0, 10.0})
    if (std::abs(m * p - raw) < std::abs(step - raw)) step = m * p;
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) t.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  return t;
}

std::string tick_label(double v, double step) {
  int decimals = 0;
  while (decimals < 6 && std::abs(step * std::pow(10.0, decimals) - std::round(step * std::pow(10.0, decimals))) > 1e-6) ++decimals;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void draw_scale_bar(io::Image8& im, double metres_per_pixel) {
  if (!(metres_per_pixel > 0)) return;
  const double len_m = nice_length(0.2 * im.width * metres_per_pixel);
  const int len_px = int(std::lround(len_m / metres_per_pixel));
  if (len_px < 4) return;
  const int x = kPad, y = im.height - kPad - 6;
  char label[32];
  std::snprintf(label, sizeof label, len_m >= 1 ? "%.0f m" : "%.2g m", len_m);
  fill_rect(im, x - 2, y - kLine - 2, std::max(len_px, text_width(label)) + 4, kLine + 10, kBlack);
  fill_rect(im, x, y, len_px, 5, kWhite);
  draw_text(im, x, y - kLine, label, kWhite);
}

io::Image8 colour_bar(Colormap map, double lo, double hi, const std::string& label, int height) {
  const std::vector<double> ticks = nice_ticks(lo, hi);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
  int label_w = 0;
  for (double t : ticks) label_w = std::max(label_w, text_width(tick_label(t, step)));
  const int bar_w = 16, bar_h = std::max(height - 2 * kLine - kPad, 20);
  const int top = kLine + kPad / 2;
  io::Image8 im = blank(std::max(kPad + bar_w + 6 + label_w, text_width(label)) + kPad, bar_h + 2 * kLine + kPad, kFigureBackground);
  draw_text(im, 0, 0, label, kFigureText);
  for (int y = 0; y < bar_h; ++y) fill_rect(im, kPad, top + y, bar_w, 1, colour(map, 1.0 - double(y) / (bar_h - 1)));  // hi at the top
  for (double t : ticks) {
    const int y = top + int(std::lround((hi - t) / (hi - lo) * (bar_h - 1)));
    fill_rect(im, kPad + bar_w, y, 4, 1, kFigureText);
    draw_text(im, kPad + bar_w + 6, std::clamp(y - kGlyphH / 2, 0, im.height - kGlyphH), tick_label(t, step), kFigureText);
  }
  return im;
}

io::Image8 legend(const std::vector<std::pair<std::string, Rgb>>& entries) {
  int w = 0;
  for (const auto& [name, c] : entries) w = std::max(w, text_width(name));
  io::Image8 im = blank(kPad + 12 + 6 + w + kPad, std::max<int>(1, int(entries.size()) * (kLine + 4)), kFigureBackground);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int y = int(i) * (kLine + 4);
    fill_rect(im, kPad, y, 12, 12, entries[i].second);
    draw_text(im, kPad + 18, y + 2, entries[i].first, kFigureText);
  }
  return im;
}

io::Image8 compose(const std::string& title, const std::vector<io::Image8>& panels) {
  int w = kPad, h = 0;
  for (const io::Image8& p : panels) w += p.width + kPad, h = std::max(h, p.height);
  const int title_h = 2 * kGlyphH + 2 * kPad;
  io::Image8 im = blank(std::max(w, text_width(title, 2) + 2 * kPad), title_h + h + kPad, kFigureBackground);
  draw_text(im, kPad, kPad, title, kFigureText, 2);
  int x = kPad;
  for (const io::Image8& p : panels) blit(im, p, x, title_h), x += p.width + kPad;
  return im;
}

}  // namespace sylva::viz
