#pragma once
// Drawing on RGB images (io::Image8, 3 channels, row 0 at the top): rectangles, lines, copies,
// and text in a built-in 5x7 pixel font (digits, letters, common punctuation), so that figures
// need no font library. Everything clips at the image border.
#include <string_view>

#include "sylva/io/image.hpp"
#include "sylva/viz/colormap.hpp"

namespace sylva::viz {

inline constexpr Rgb kWhite{255, 255, 255}, kBlack{0, 0, 0};

io::Image8 blank(int width, int height, Rgb background);
void fill_rect(io::Image8& im, int x, int y, int w, int h, Rgb c);
// Integer-stepped line of the given thickness (pixels) between pixel centres.
void draw_line(io::Image8& im, double x0, double y0, double x1, double y1, Rgb c, int thickness = 1);
// Copies src (3 channels) with its top-left corner at (x, y).
void blit(io::Image8& dst, const io::Image8& src, int x, int y);
// Each pixel repeated factor x factor times (factor >= 1).
io::Image8 upscale(const io::Image8& im, int factor);

// Glyphs are 5 x 7 pixels with 1 pixel spacing, times `scale`; characters without a glyph are blank.
inline constexpr int kGlyphW = 5, kGlyphH = 7;
int text_width(std::string_view text, int scale = 1);
bool has_glyph(char ch);
// Text with its top-left corner at (x, y).
void draw_text(io::Image8& im, int x, int y, std::string_view text, Rgb c, int scale = 1);

}  // namespace sylva::viz
