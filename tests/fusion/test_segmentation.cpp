// Segmentation back ends: class maps, files, injected noise, and opencv-dnn with a model file
// the test writes itself (a Darknet 1x1 convolution: logits = 10 x RGB).
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "sylva/core/error.hpp"
#include "sylva/fusion/segmentation.hpp"
#include "sylva_testing.hpp"

using namespace sylva;
using namespace sylva::fusion;

namespace {

io::Image8 gray(int w, int h, std::uint8_t v) { return {w, h, 1, std::vector<std::uint8_t>(std::size_t(w) * h, v)}; }

// A Darknet network: one 1x1 convolution, 3 -> 3 channels, logits_c = gain * x_c (+ bias_c).
void write_darknet(const std::string& cfg, const std::string& weights, int size, float gain) {
  std::ofstream(cfg) << "[net]\nwidth=" << size << "\nheight=" << size
                     << "\nchannels=3\n\n[convolutional]\nfilters=3\nsize=1\nstride=1\npad=0\nactivation=linear\n";
  std::ofstream f(weights, std::ios::binary);
  const std::int32_t version[3] = {0, 2, 0};
  const std::uint64_t seen = 0;
  f.write(reinterpret_cast<const char*>(version), sizeof version);
  f.write(reinterpret_cast<const char*>(&seen), sizeof seen);
  const float bias[3] = {0, 0, 0};
  f.write(reinterpret_cast<const char*>(bias), sizeof bias);
  for (int o = 0; o < 3; ++o)
    for (int i = 0; i < 3; ++i) {
      const float w = o == i ? gain : 0.0f;
      f.write(reinterpret_cast<const char*>(&w), sizeof w);
    }
}

}  // namespace

TEST(ClassMap, RellisFileAndErrors) {
  const ClassMap m = load_class_map(std::string(SYLVA_SOURCE_DIR) + "/data/classes/rellis3d.yaml");
  EXPECT_EQ(m(3), 2);   // grass
  EXPECT_EQ(m(4), 5);   // tree -> canopy
  EXPECT_EQ(m(19), 3);  // bush -> shrub
  EXPECT_EQ(m(33), 1);  // mud -> ground
  EXPECT_EQ(m(200), 0); // not listed -> unknown
  sylva::testing::TempDir tmp;
  sylva::testing::spit(tmp.file("bad.yaml"), "to_sylva:\n  3: 12\n");
  EXPECT_THROW(load_class_map(tmp.file("bad.yaml")), Error);
  sylva::testing::spit(tmp.file("empty.yaml"), "name: x\n");
  EXPECT_THROW(load_class_map(tmp.file("empty.yaml")), Error);
}

TEST(Segmentation, FilesMapsIdsAndReadsConfidence) {
  io::Image8 cls = gray(4, 2, 3);
  cls.data[1] = 4;
  io::Image8 conf = gray(4, 2, 255);
  conf.data[1] = 51;
  ClassMap m;
  m.to_sylva = {{3, 2}, {4, 5}};
  const Segmentation s = segment_files(cls, conf, &m);
  EXPECT_EQ(s.label_at(0, 0), 2);
  EXPECT_EQ(s.label_at(1, 0), 5);
  EXPECT_FLOAT_EQ(s.confidence_at(1, 0), 0.2f);
  EXPECT_FLOAT_EQ(s.confidence_at(0, 1), 1.0f);
  EXPECT_FLOAT_EQ(segment_files(cls, {}, &m).confidence_at(1, 0), 1.0f);
  EXPECT_THROW(segment_files(cls, gray(3, 2, 0), &m), Error);
  EXPECT_THROW(segment_files(io::Image8{4, 2, 3, std::vector<std::uint8_t>(24)}, {}, &m), Error);
}

TEST(Segmentation, GroundTruthNoise) {
  // Left half class 1, right half class 4: a border at u = 49.5.
  io::Image8 l = gray(100, 100, 1);
  for (int v = 0; v < 100; ++v)
    for (int u = 50; u < 100; ++u) l.data[std::size_t(v) * 100 + u] = 4;
  const Segmentation clean = segment_ground_truth(l);
  EXPECT_EQ(clean.label, l.data);
  NoiseConfig n;
  n.border_px = 2, n.border_confidence = 0.4;
  const Segmentation b = segment_ground_truth(l, n);
  for (int u = 0; u < 100; ++u) {
    const bool border = u >= 48 && u <= 51;  // within 2 px of a pixel of the other class
    EXPECT_FLOAT_EQ(b.confidence_at(u, 50), border ? 0.4f : 1.0f) << u;
  }
  n = NoiseConfig{};
  n.flip_probability = 0.2, n.flip_confidence = 0.3, n.seed = 5;
  const Segmentation f = segment_ground_truth(l, n);
  std::size_t flipped = 0;
  for (std::size_t i = 0; i < f.label.size(); ++i) {
    if (f.label[i] == l.data[i]) continue;
    ++flipped;
    EXPECT_FLOAT_EQ(f.confidence[i], 0.3f);
    EXPECT_GE(f.label[i], 1);
    EXPECT_LE(f.label[i], 9);
  }
  EXPECT_NEAR(double(flipped) / 1e4, 0.2, 0.02);
  EXPECT_EQ(segment_ground_truth(l, n).label, f.label);  // deterministic for a seed
}

TEST(Segmentation, OpenCvDnnDarknetModel) {
  sylva::testing::TempDir tmp;
  write_darknet(tmp.file("net.cfg"), tmp.file("net.weights"), 4, 10.0f);
  sylva::testing::spit(tmp.file("map.yaml"), "to_sylva:\n  0: 1\n  1: 2\n  2: 5\n");
  SegmentationConfig c;
  c.backend = "opencv-dnn";
  c.class_map = tmp.file("map.yaml");
  c.dnn.model = tmp.file("net.weights"), c.dnn.model_config = tmp.file("net.cfg");
  c.dnn.input_width = c.dnn.input_height = 4;  // a 40x20 image is resized to 4x4 (§V-B)
  // Left half pure red, right half mostly blue with some green.
  CameraFrame frame;
  frame.rgb = {40, 20, 3, std::vector<std::uint8_t>(40 * 20 * 3, 0)};
  for (int v = 0; v < 20; ++v)
    for (int u = 0; u < 40; ++u) {
      std::uint8_t* p = &frame.rgb.data[3 * (std::size_t(v) * 40 + u)];
      if (u < 20) p[0] = 255;
      else p[1] = 51, p[2] = 204;
    }
  const auto seg = make_segmenter(c)->segment(frame);
  ASSERT_EQ(seg.width, 40);
  ASSERT_EQ(seg.height, 20);
  // Softmax by hand: red -> logits (10, 0, 0); blue-green -> (0, 2, 8).
  const double p_red = std::exp(10.0) / (std::exp(10.0) + 2.0);
  const double p_blue = std::exp(8.0) / (std::exp(8.0) + std::exp(2.0) + 1.0);
  for (int v = 0; v < 20; ++v)
    for (int u = 0; u < 40; ++u) {
      ASSERT_EQ(seg.label_at(u, v), u < 20 ? 1 : 5) << u << "," << v;
      ASSERT_NEAR(seg.confidence_at(u, v), u < 20 ? p_red : p_blue, 1e-4) << u << "," << v;
    }
  // The model wants BGR: red now lands in channel 2.
  c.dnn.swap_rb = true;
  EXPECT_EQ(make_segmenter(c)->segment(frame).label_at(0, 0), 5);
  // Errors are one line, naming the file.
  c.dnn.model = tmp.file("missing.weights");
  EXPECT_THROW(make_segmenter(c), Error);
  c.backend = "magic";
  EXPECT_THROW(make_segmenter(c), Error);
}
