// sylva_viz (issue 11): colour maps against matplotlib's tables, perceptual order (CIE L*), the
// font, round ticks and scale bars, north-up rasters, paths on the map, the truth alignment,
// base64 (RFC 4648 vectors) and report.html's embedded images.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "sylva/core/classes.hpp"
#include "sylva/io/image.hpp"
#include "sylva/viz/annotate.hpp"
#include "sylva/viz/colormap.hpp"
#include "sylva/viz/decimate.hpp"
#include "sylva/viz/draw.hpp"
#include "sylva/viz/figures.hpp"
#include "sylva/viz/raster.hpp"
#include "sylva/viz/report_html.hpp"
#include "sylva/viz/svg.hpp"
#include "sylva/viz/trajectory_error.hpp"
#include "sylva_testing.hpp"

using namespace sylva;
using namespace sylva::viz;

namespace {

Rgb pixel(const io::Image8& im, int x, int y) {
  const std::uint8_t* p = &im.data[(std::size_t(y) * im.width + x) * 3];
  return {p[0], p[1], p[2]};
}

void expect_near(Rgb a, Rgb b, int tol, const std::string& what) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(int(a[k]), int(b[k]), tol) << what << " channel " << k;
}

}  // namespace

TEST(Colormap, MatchesMatplotlibBetweenControlPoints) {
  // Entries i of matplotlib's 256-colour viridis and magma (_cm_listed.py), t = i / 255.
  struct Ref { Colormap map; int i; Rgb rgb; };
  const Ref refs[] = {{Colormap::Viridis, 25, {72, 36, 117}},  {Colormap::Viridis, 76, {53, 95, 141}},
                      {Colormap::Viridis, 140, {30, 156, 137}}, {Colormap::Viridis, 230, {189, 223, 38}},
                      {Colormap::Magma, 25, {20, 14, 54}},      {Colormap::Magma, 76, {100, 26, 128}},
                      {Colormap::Magma, 140, {202, 62, 114}},   {Colormap::Magma, 230, {254, 207, 146}}};
  for (const Ref& r : refs) expect_near(colour(r.map, r.i / 255.0), r.rgb, 3, "entry " + std::to_string(r.i));
  expect_near(colour(Colormap::Viridis, 0.0), {68, 1, 84}, 0, "viridis 0");
  expect_near(colour(Colormap::Viridis, 1.0), {253, 231, 37}, 0, "viridis 1");
  // cividis: d3-scale-chromatic's polynomial fit of matplotlib's cividis at t = 0.3 and 0.9.
  expect_near(colour(Colormap::Cividis, 0.3), {77, 86, 109}, 3, "cividis 0.3");
  expect_near(colour(Colormap::Cividis, 0.9), {234, 209, 86}, 3, "cividis 0.9");
  expect_near(colour(Colormap::Viridis, -2.0), colour(Colormap::Viridis, 0.0), 0, "clamped");
  expect_near(colour(Colormap::Viridis, std::nan("")), colour(Colormap::Viridis, 0.0), 0, "NaN");
}

TEST(Colormap, LightnessRisesMonotonically) {
  for (Colormap m : {Colormap::Viridis, Colormap::Cividis, Colormap::Magma}) {
    double prev = -1;
    for (int i = 0; i <= 100; ++i) {
      const double L = lightness(colour(m, i / 100.0));
      EXPECT_GT(L, prev - 0.3) << "t = " << i / 100.0;  // rounding to 8 bits may step back a hair
      prev = L;
    }
    EXPECT_GT(lightness(colour(m, 1.0)) - lightness(colour(m, 0.0)), 60.0);
  }
  EXPECT_NEAR(lightness({255, 255, 255}), 100.0, 1e-6);  // CIE L* anchors
  EXPECT_NEAR(lightness({0, 0, 0}), 0.0, 1e-6);
  EXPECT_NEAR(lightness({119, 119, 119}), 50.0, 0.5);  // sRGB grey 119 is L* 50
}

TEST(Colormap, ClassPaletteIsDistinct) {
  std::set<Rgb> seen;
  for (int c = 0; c < kNumClasses; ++c) seen.insert(class_colour(c));
  EXPECT_EQ(seen.size(), std::size_t(kNumClasses));
}

TEST(Draw, EveryLabelCharacterHasADistinctGlyph) {
  std::string used = "0123456789.-+%/()=^:_ m deg log-odds p trav. top z not observed free ground truth estimate";
  for (int c = 0; c < kNumClasses; ++c) used += class_name(std::uint16_t(c));
  for (char ch : used) EXPECT_TRUE(has_glyph(ch)) << "'" << ch << "'";
  std::set<std::vector<std::uint8_t>> bitmaps;
  const std::string all = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz.,-+%/():_=^*<>";
  for (char ch : all) {
    io::Image8 im = blank(kGlyphW, kGlyphH, kBlack);
    draw_text(im, 0, 0, std::string(1, ch), kWhite);
    EXPECT_TRUE(bitmaps.insert(im.data).second) << "glyph of '" << ch << "' repeats another";
  }
  EXPECT_EQ(text_width("ab", 2), (2 * 6 - 1) * 2);
}

TEST(Annotate, RoundLengthsAndTicks) {
  EXPECT_DOUBLE_EQ(nice_length(7.3), 5.0);
  EXPECT_DOUBLE_EQ(nice_length(19.0), 10.0);
  EXPECT_DOUBLE_EQ(nice_length(0.3), 0.2);
  const std::vector<double> t = nice_ticks(0.0, 1.0);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_NEAR(t[1], 0.2, 1e-12);
  EXPECT_EQ(tick_label(0.4, 0.2), "0.4");
  EXPECT_EQ(tick_label(15.0, 5.0), "15");
  const std::vector<double> h = nice_ticks(-1.3, 2.2);  // step 1: -1, 0, 1, 2
  ASSERT_EQ(h.size(), 4u);
  EXPECT_EQ(h.front(), -1.0);
}

TEST(Annotate, ScaleBarLengthIsTheRoundLength) {
  io::Image8 im = blank(500, 200, {50, 50, 50});
  draw_scale_bar(im, 0.1);  // 50 m wide: a fifth is 10 m = 100 px
  int white = 0;
  const int y = im.height - 10 - 6 + 2;
  for (int x = 0; x < im.width; ++x) white += pixel(im, x, y) == kWhite;
  EXPECT_EQ(white, 100);
}

TEST(Annotate, ColourBarRunsFromHighAtTheTop) {
  const io::Image8 bar = colour_bar(Colormap::Magma, 0.0, 90.0, "deg", 300);
  // The bar column x = 10 + 8: first and last rows of the bar itself.
  int first = -1, last = -1;
  for (int y = 0; y < bar.height; ++y)
    if (pixel(bar, 18, y) != kFigureBackground) last = y, first = first < 0 ? y : first;
  ASSERT_GT(last - first, 200);
  expect_near(pixel(bar, 18, first), colour(Colormap::Magma, 1.0), 2, "top");
  expect_near(pixel(bar, 18, last), colour(Colormap::Magma, 0.0), 2, "bottom");
}

TEST(Raster, NorthUpAndGeoreferenced) {
  Raster r{{0.f, 1.f, NAN, 0.5f}, 2, 2, 10.0, 20.0, 0.5};  // row 0 = y 20..20.5
  const io::Image8 im = render_scalar(r, Colormap::Viridis, 0.0, 1.0, {1, 2, 3});
  EXPECT_EQ(pixel(im, 0, 1), colour(Colormap::Viridis, 0.0));  // row 0 at the bottom
  EXPECT_EQ(pixel(im, 1, 1), colour(Colormap::Viridis, 1.0));
  EXPECT_EQ(pixel(im, 0, 0), (Rgb{1, 2, 3}));
  std::vector<map::OccupiedVoxel> v(3);
  v[0].key = {4, -2, 0}, v[0].center = {0.5, -0.3, 0.1}, v[0].p_traversability = 0.9f, v[0].scored = true;
  v[1].key = {4, -2, 7}, v[1].center = {0.5, -0.3, 1.5}, v[1].p_traversability = 0.2f, v[1].scored = true;
  v[2].key = {6, -1, 3}, v[2].center = {0.7, -0.1, 0.7};  // no score
  const Raster t = traversability_raster(v, 0.2);
  EXPECT_EQ(t.cols, 3);
  EXPECT_EQ(t.rows, 2);
  EXPECT_DOUBLE_EQ(t.origin_x, 0.8);
  EXPECT_DOUBLE_EQ(t.origin_y, -0.4);
  EXPECT_FLOAT_EQ(t.values[0], 0.9f);  // the lowest scored voxel, not the canopy above
  EXPECT_TRUE(std::isnan(t.values[1 * 3 + 2]));
  const Raster h = occupancy_height_raster(v, 0.2);
  EXPECT_FLOAT_EQ(h.values[0], 1.5f);  // the highest
  EXPECT_FLOAT_EQ(h.values[1 * 3 + 2], 0.7f);
}

TEST(Figures, PathIsDrawnWhereTheWorldPointIs) {
  Raster r{std::vector<float>(100 * 50, 0.5f), 50, 100, -5.0, -2.5, 0.1};  // x -5..5, y -2.5..2.5
  const io::Image8 f = trajectory_figure(r, {{-4, 0, 0}, {4, 0, 0}}, {});
  const io::Image8 base = trajectory_figure(r, {}, {});
  ASSERT_EQ(f.width, base.width);
  const int s = display_scale(50, 100);  // 6 px per cell
  EXPECT_EQ(s, 6);
  // The panel starts at (10, title height); world (0, 0) is cell (50, 25) from the top-left.
  const int title_h = 2 * kGlyphH + 20, x = 10 + 50 * s, y = title_h + 25 * s;
  EXPECT_EQ(pixel(f, x, y), kWhite);
  EXPECT_NE(pixel(base, x, y), kWhite);
  EXPECT_NE(pixel(f, x, y + 10), kWhite);  // 3 px thick, not more
}

TEST(Figures, LayerFiguresPickTheirColourMap) {
  Raster slope{{0.f, float(M_PI / 2)}, 1, 2, 0, 0, 0.1};
  const io::Image8 f = layer_figure("slope_merged", slope);
  // Cell (0, 0) = 0 deg (magma 0), cell (1, 0) = 90 deg (magma 1); panel at (10, title height).
  const int s = display_scale(1, 2), title_h = 2 * kGlyphH + 20;
  EXPECT_EQ(pixel(f, 10 + s / 2, title_h + 2), colour(Colormap::Magma, 0.0));
  EXPECT_EQ(pixel(f, 10 + s + s / 2, title_h + 2), colour(Colormap::Magma, 1.0));
  Raster classes{{1.f, 4.f}, 1, 2, 0, 0, 0.1};
  const io::Image8 c = layer_figure("ground_class", classes);
  EXPECT_EQ(pixel(c, 10 + s / 2, title_h + 2), class_colour(1));
  EXPECT_EQ(pixel(c, 10 + s + s / 2, title_h + 2), class_colour(4));
}

TEST(TrajectoryError, TruthMovedIntoTheEstimateFrame) {
  io::Trajectory est, gt;
  const SE3 T(SO3::exp(Eigen::Vector3d(0, 0, 0.7)), Eigen::Vector3d(3, -2, 1));  // estimate -> truth world
  for (int i = 0; i < 20; ++i) {
    const double t = 0.1 * i;
    const SE3 P(SO3::exp(Eigen::Vector3d(0, 0, 0.05 * i)), Eigen::Vector3d(t * 2, std::sin(t), 0.1 * t));
    est.stamps.push_back(t), est.poses.push_back(P);
    gt.stamps.push_back(t), gt.poses.push_back(T * P);
  }
  const auto a = align_truth(gt, est);
  ASSERT_TRUE(a);
  EXPECT_TRUE(a->se3_aligned);
  ASSERT_EQ(a->truth.size(), est.size());
  for (std::size_t i = 0; i < est.size(); ++i) {
    EXPECT_LT((a->truth.poses[i].translation() - est.poses[i].translation()).norm(), 1e-6);
    EXPECT_LT(a->error_m[i], 1e-6);
  }
  double length = 0;
  for (std::size_t i = 1; i < gt.size(); ++i) length += (gt.poses[i].translation() - gt.poses[i - 1].translation()).norm();
  EXPECT_NEAR(a->distance_m.back(), length, 1e-9);
  // A standing start cannot be aligned: anchored at the first pose.
  io::Trajectory still = est, still_gt = gt;
  for (auto& p : still.poses) p = est.poses[0];
  for (auto& p : still_gt.poses) p = T * est.poses[0];
  const auto b = align_truth(still_gt, still);
  ASSERT_TRUE(b);
  EXPECT_FALSE(b->se3_aligned);
  EXPECT_LT((b->truth.poses[5].translation() - est.poses[0].translation()).norm(), 1e-9);
}

TEST(Report, Base64RfcVectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\xff\xfe", 2)), "//4=");
}

TEST(Report, SvgChartsHaveOneMarkPerValue) {
  const std::string bars = svg_bar_chart({{"odometry", 12.5, 20.0}, {"mapping", 3.0, 0.0}}, "ms");
  std::size_t rects = 0;
  for (std::size_t p = bars.find("<rect"); p != std::string::npos; p = bars.find("<rect", p + 1)) ++rects;
  EXPECT_EQ(rects, 2u);
  EXPECT_NE(bars.find(">odometry<"), std::string::npos);
  const std::string line = svg_line_chart({0, 1, 2}, {0.1, 0.2, 0.15}, "distance (m)", "error <m>");
  const std::size_t p = line.find("points=\"");
  ASSERT_NE(p, std::string::npos);
  const std::string pts = line.substr(p + 8, line.find('"', p + 8) - p - 8);
  EXPECT_EQ(std::count(pts.begin(), pts.end(), ','), 3);
  EXPECT_NE(line.find("error &lt;m&gt;"), std::string::npos);
}

TEST(Report, HtmlEmbedsTheImagesAndTheHeadline) {
  sylva::testing::TempDir dir;
  std::filesystem::create_directories(dir.path() / "figures");
  io::Image8 im = blank(7, 3, {10, 200, 30});
  io::write_png(dir.file("figures/a.png"), im);
  const nlohmann::json report = {{"frames", 12}, {"hz", 8.25}, {"timing_ms", {{"odometry", {{"mean", 10.0}, {"p95", 14.0}}}}},
                                 {"map", {{"voxel_traversability_accuracy", 0.9876}}}};
  write_report_html(dir.path().string(), report);
  const std::string html = sylva::testing::slurp(dir.file("report.html"));
  EXPECT_NE(html.find("8.25 Hz"), std::string::npos);
  EXPECT_NE(html.find("0.9876"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  for (const char* remote : {"src=\"http", "href=\"http", "<script", "<link"})
    EXPECT_EQ(html.find(remote), std::string::npos) << remote;  // self-contained, nothing fetched
  EXPECT_EQ(html.find("src=\"figures"), std::string::npos);
  // The embedded PNG decodes to the original.
  const std::string tag = "data:image/png;base64,";
  const std::size_t p = html.find(tag);
  ASSERT_NE(p, std::string::npos);
  const std::string b64 = html.substr(p + tag.size(), html.find('"', p) - p - tag.size());
  EXPECT_EQ(b64, base64(sylva::testing::slurp(dir.file("figures/a.png"))));
}

TEST(Decimate, OnePointPerDoubledCellUnderTheCap) {
  std::vector<Eigen::Vector3d> p;
  for (int x = 0; x < 40; ++x)
    for (int y = 0; y < 40; ++y) p.emplace_back(0.1 * x + 0.05, 0.1 * y + 0.05, 0.05);  // 1600 voxel centres, 0.1 m
  const auto all = decimate(p, 0, 0.1);
  EXPECT_EQ(all.kept.size(), 1600u);
  const auto d = decimate(p, 500, 0.1);
  // 0.2 m cells: 20 x 20 = 400 <= 500 (0.1 m would keep 1600).
  EXPECT_DOUBLE_EQ(d.cell_m, 0.2);
  EXPECT_EQ(d.kept.size(), 400u);
  std::set<std::pair<int, int>> cells;
  for (std::size_t i : d.kept) cells.insert({int(p[i].x() / 0.2), int(p[i].y() / 0.2)});
  EXPECT_EQ(cells.size(), 400u);  // one per cell
  EXPECT_LE(decimate(p, 50, 0.1).kept.size(), 50u);
}
