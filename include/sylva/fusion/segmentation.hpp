#pragma once
// Camera semantic segmentation (Overcoming Nature §III, §V-B): one interface, image in,
// class image + confidence image out, with three back ends: the simulator's ground truth
// (with optional injected noise), precomputed files from any external model, and any
// model OpenCV 4.6's DNN module loads. OpenCV stays inside src/fusion.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sylva/core/class_map.hpp"
#include "sylva/io/image.hpp"

namespace sylva::fusion {

// Per-pixel sylva class (classes.hpp) and confidence in [0, 1], row-major.
struct Segmentation {
  int width = 0, height = 0;
  std::vector<std::uint8_t> label;
  std::vector<float> confidence;
  std::uint8_t label_at(int u, int v) const { return label[std::size_t(v) * width + u]; }
  float confidence_at(int u, int v) const { return confidence[std::size_t(v) * width + u]; }
};


// Injected errors for the ground-truth back end (so fusion is tested against realistic errors).
struct NoiseConfig {
  double flip_probability = 0.0;   // a pixel takes a random other class
  double flip_confidence = 0.3;    // confidence of a flipped pixel
  int border_px = 0;               // pixels within this distance of a pixel of another class ...
  double border_confidence = 0.4;  // ... get this confidence
  std::uint64_t seed = 1;
  template <class V>
  void visit(V& v) {
    v("flip_probability", flip_probability); v("flip_confidence", flip_confidence);
    v("border_px", border_px); v("border_confidence", border_confidence); v("seed", seed);
  }
};

struct DnnConfig {
  std::string model;          // .onnx, .t7, .caffemodel, .pb, .weights (Darknet), ...
  std::string model_config;   // .prototxt, .pbtxt, .cfg where the format needs one
  int input_width = 512, input_height = 512;  // images are resized to this before inference (§V-B)
  double scale = 1.0 / 255.0;                 // pixel value * scale after subtracting mean
  std::vector<double> mean = {0.0, 0.0, 0.0}; // RGB
  bool swap_rb = false;  // the model wants BGR (sylva images are RGB)
  bool softmax = true;   // the output holds logits (false: already probabilities)
  template <class V>
  void visit(V& v) {
    v("model", model); v("model_config", model_config); v("input_width", input_width);
    v("input_height", input_height); v("scale", scale); v("mean", mean); v("swap_rb", swap_rb); v("softmax", softmax);
  }
};

struct SegmentationConfig {
  std::string backend = "ground-truth";  // ground-truth | files | opencv-dnn
  std::string class_map;                 // YAML (files, opencv-dnn); empty: ids are sylva ids
  NoiseConfig noise;                     // ground-truth
  DnnConfig dnn;                         // opencv-dnn
  template <class V>
  void visit(V& v) {
    v("backend", backend); v("class_map", class_map); v("noise", noise); v("dnn", dnn);
  }
};

// What a back end sees of one camera frame. rgb for opencv-dnn; label_image (sylva ids) for
// ground-truth; class_image (model ids) and confidence_image (0..255 -> 0..1, empty = 1) for files.
struct CameraFrame {
  io::Image8 rgb;
  io::Image8 label_image;
  io::Image8 class_image;
  io::Image8 confidence_image;
};

class Segmenter {
 public:
  virtual ~Segmenter() = default;
  virtual Segmentation segment(const CameraFrame& frame) = 0;
};
// Throws sylva::Error for an unknown back end or a model that does not load.
std::unique_ptr<Segmenter> make_segmenter(const SegmentationConfig& config);

// The back ends as free functions.
Segmentation segment_ground_truth(const io::Image8& label_image, const NoiseConfig& noise = {});
Segmentation segment_files(const io::Image8& class_image, const io::Image8& confidence_image, const ClassMap* map);

// Any image OpenCV reads (PNG, JPEG, ...) as 8-bit RGB; label images keep one channel.
io::Image8 read_image(const std::string& path, bool keep_gray = false);

}  // namespace sylva::fusion
