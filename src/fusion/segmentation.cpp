// Segmentation back ends: ground truth (+ injected noise), files, class maps (Overcoming Nature §III).
#include <algorithm>
#include <random>

#include "sylva/core/classes.hpp"
#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"
#include "sylva/fusion/segmentation.hpp"

namespace sylva::fusion {

namespace {

void check_gray(const io::Image8& img, const char* what) {
  if (img.channels != 1 || img.width <= 0 || img.height <= 0 ||
      img.data.size() != std::size_t(img.width) * img.height)
    throw Error(std::string(what) + " must be a one-channel 8-bit image (got " + std::to_string(img.channels) +
                " channels, " + std::to_string(img.width) + "x" + std::to_string(img.height) + ")");
}

// Pixels within r >= 1 (Chebyshev) of a pixel with another class: the pixels that differ from a
// 4-neighbour (distance 1), grown by r - 1 with a separable max filter.
std::vector<std::uint8_t> border_mask(const Segmentation& s, int r) {
  const int w = s.width, h = s.height;
  std::vector<std::uint8_t> m(s.label.size(), 0), tmp(s.label.size(), 0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const std::uint8_t l = s.label_at(u, v);
      if ((u + 1 < w && s.label_at(u + 1, v) != l) || (v + 1 < h && s.label_at(u, v + 1) != l) ||
          (u > 0 && s.label_at(u - 1, v) != l) || (v > 0 && s.label_at(u, v - 1) != l))
        m[std::size_t(v) * w + u] = 1;
    }
  r -= 1;
  for (int pass = 0; pass < 2 && r > 0; ++pass) {  // rows, then columns
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        std::uint8_t any = 0;
        for (int d = -r; d <= r && !any; ++d) {
          const int uu = pass == 0 ? u + d : u, vv = pass == 0 ? v : v + d;
          if (uu >= 0 && uu < w && vv >= 0 && vv < h) any = m[std::size_t(vv) * w + uu];
        }
        tmp[std::size_t(v) * w + u] = any;
      }
    std::swap(m, tmp);
  }
  return m;
}

}  // namespace

Segmentation segment_ground_truth(const io::Image8& label_image, const NoiseConfig& noise) {
  check_gray(label_image, "ground-truth label image");
  Segmentation s;
  s.width = label_image.width, s.height = label_image.height;
  s.label = label_image.data;
  s.confidence.assign(s.label.size(), 1.0f);
  if (noise.border_px > 0) {
    const std::vector<std::uint8_t> border = border_mask(s, noise.border_px);
    for (std::size_t i = 0; i < border.size(); ++i)
      if (border[i]) s.confidence[i] = float(noise.border_confidence);
  }
  if (noise.flip_probability > 0.0) {
    std::mt19937_64 rng(noise.seed);  // fixed sequence for a seed (the distributions are hand-made)
    const auto uniform = [&] { return double(rng() >> 11) * 0x1.0p-53; };
    for (std::size_t i = 0; i < s.label.size(); ++i) {
      if (uniform() >= noise.flip_probability) continue;
      // Another class among 1..kNumClasses-1 (ground .. sky).
      const auto other = std::uint8_t(1 + rng() % (kNumClasses - 2));
      s.label[i] = other >= s.label[i] ? std::uint8_t(other + 1) : other;
      if (s.label[i] >= kNumClasses) s.label[i] = 1;
      s.confidence[i] = float(noise.flip_confidence);
    }
  }
  return s;
}

Segmentation segment_files(const io::Image8& class_image, const io::Image8& confidence_image, const ClassMap* map) {
  check_gray(class_image, "class image");
  Segmentation s;
  s.width = class_image.width, s.height = class_image.height;
  s.label.resize(class_image.data.size());
  for (std::size_t i = 0; i < s.label.size(); ++i) {
    const std::uint8_t id = class_image.data[i];
    s.label[i] = map ? (*map)(id) : (id < kNumClasses ? id : 0);
  }
  if (confidence_image.data.empty()) {
    s.confidence.assign(s.label.size(), 1.0f);
  } else {
    check_gray(confidence_image, "confidence image");
    if (confidence_image.width != s.width || confidence_image.height != s.height)
      throw Error("confidence image is " + std::to_string(confidence_image.width) + "x" +
                  std::to_string(confidence_image.height) + ", the class image " + std::to_string(s.width) + "x" +
                  std::to_string(s.height));
    s.confidence.resize(s.label.size());
    for (std::size_t i = 0; i < s.label.size(); ++i) s.confidence[i] = float(confidence_image.data[i]) / 255.0f;
  }
  return s;
}

}  // namespace sylva::fusion
