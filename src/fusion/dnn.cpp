// The OpenCV parts: any image file, and the opencv-dnn back end (Overcoming Nature §V-B:
// images resized to a fixed resolution before inference; softmax -> class + confidence).
#include <cmath>
#include <optional>

#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sylva/core/error.hpp"
#include "sylva/fusion/segmentation.hpp"

namespace sylva::fusion {

io::Image8 read_image(const std::string& path, bool keep_gray) {
  cv::Mat m;
  try {
    m = cv::imread(path, keep_gray ? cv::IMREAD_UNCHANGED : cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw Error("cannot read image: " + std::string(e.what()), path);
  }
  if (m.empty()) throw Error("cannot read image", path);
  if (m.depth() != CV_8U) throw Error("image must be 8-bit", path);
  io::Image8 img;
  if (keep_gray) {
    if (m.channels() != 1) throw Error("label image must have one channel, it has " + std::to_string(m.channels()), path);
  } else {
    cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
  }
  img.width = m.cols, img.height = m.rows, img.channels = m.channels();
  m = m.isContinuous() ? m : m.clone();
  img.data.assign(m.data, m.data + m.total() * m.elemSize());
  return img;
}

namespace {

class GroundTruthSegmenter : public Segmenter {
 public:
  explicit GroundTruthSegmenter(NoiseConfig n) : noise_(n) {}
  Segmentation segment(const CameraFrame& f) override {
    Segmentation s = segment_ground_truth(f.label_image, noise_);
    ++noise_.seed;  // new noise every frame, same sequence every run
    return s;
  }

 private:
  NoiseConfig noise_;
};

class FilesSegmenter : public Segmenter {
 public:
  explicit FilesSegmenter(std::optional<ClassMap> m) : map_(std::move(m)) {}
  Segmentation segment(const CameraFrame& f) override {
    return segment_files(f.class_image, f.confidence_image, map_ ? &*map_ : nullptr);
  }

 private:
  std::optional<ClassMap> map_;
};

class DnnSegmenter : public Segmenter {
 public:
  DnnSegmenter(const DnnConfig& c, std::optional<ClassMap> m) : cfg_(c), map_(std::move(m)) {
    if (c.model.empty()) throw Error("opencv-dnn needs a model file (dnn.model)");
    if (c.input_width <= 0 || c.input_height <= 0) throw Error("opencv-dnn input size must be positive");
    if (c.mean.size() != 3) throw Error("opencv-dnn mean must have 3 values (RGB)");
    try {
      net_ = cv::dnn::readNet(c.model, c.model_config);
    } catch (const cv::Exception& e) {
      throw Error("OpenCV cannot load the model: " + firstline(e.what()), c.model);
    }
    if (net_.empty()) throw Error("OpenCV cannot load the model", c.model);
  }

  Segmentation segment(const CameraFrame& f) override {
    const io::Image8& img = f.rgb;
    if (img.channels != 3 || img.data.size() != std::size_t(img.width) * img.height * 3)
      throw Error("opencv-dnn needs an RGB image");
    const cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.data.data()));
    // (pixel - mean) * scale, resized to the fixed input size; mean is given in RGB order.
    const cv::Scalar mean = cfg_.swap_rb ? cv::Scalar(cfg_.mean[2], cfg_.mean[1], cfg_.mean[0])
                                         : cv::Scalar(cfg_.mean[0], cfg_.mean[1], cfg_.mean[2]);
    cv::Mat out;
    try {
      const cv::Mat blob = cv::dnn::blobFromImage(rgb, cfg_.scale, cv::Size(cfg_.input_width, cfg_.input_height),
                                                  mean, cfg_.swap_rb, false, CV_32F);
      net_.setInput(blob);
      out = net_.forward();
    } catch (const cv::Exception& e) {
      throw Error("OpenCV inference failed: " + firstline(e.what()), cfg_.model);
    }
    if (out.dims != 4 || out.size[0] != 1) throw Error("model output must be 1 x classes x H x W", cfg_.model);
    const int C = out.size[1], H = out.size[2], W = out.size[3];
    const float* data = out.ptr<float>();
    const std::size_t plane = std::size_t(H) * W;
    // Softmax over classes per output pixel -> best class and its probability.
    std::vector<std::uint8_t> cls(plane);
    std::vector<float> prob(plane);
    for (std::size_t p = 0; p < plane; ++p) {
      int best = 0;
      float mx = data[p];
      for (int c = 1; c < C; ++c)
        if (data[c * plane + p] > mx) mx = data[c * plane + p], best = c;
      float z = 0.0f;
      if (cfg_.softmax)
        for (int c = 0; c < C; ++c) z += std::exp(data[c * plane + p] - mx);
      cls[p] = map_ ? (*map_)(best) : std::uint8_t(best < 10 ? best : 0);
      prob[p] = cfg_.softmax ? 1.0f / z : mx;
    }
    // Back to the image size, nearest output pixel.
    Segmentation s;
    s.width = img.width, s.height = img.height;
    s.label.resize(std::size_t(s.width) * s.height);
    s.confidence.resize(s.label.size());
    for (int v = 0; v < s.height; ++v) {
      const int ov = std::min(H - 1, int((v + 0.5) * H / s.height));
      for (int u = 0; u < s.width; ++u) {
        const int ou = std::min(W - 1, int((u + 0.5) * W / s.width));
        s.label[std::size_t(v) * s.width + u] = cls[std::size_t(ov) * W + ou];
        s.confidence[std::size_t(v) * s.width + u] = prob[std::size_t(ov) * W + ou];
      }
    }
    return s;
  }

 private:
  static std::string firstline(const std::string& s) {
    std::string t = s.substr(0, s.find('\n'));
    return t.empty() ? s : t;
  }
  DnnConfig cfg_;
  std::optional<ClassMap> map_;
  cv::dnn::Net net_;
};

}  // namespace

std::unique_ptr<Segmenter> make_segmenter(const SegmentationConfig& c) {
  std::optional<ClassMap> map;
  if (!c.class_map.empty()) map = load_class_map(c.class_map);
  if (c.backend == "ground-truth") return std::make_unique<GroundTruthSegmenter>(c.noise);
  if (c.backend == "files") return std::make_unique<FilesSegmenter>(std::move(map));
  if (c.backend == "opencv-dnn") return std::make_unique<DnnSegmenter>(c.dnn, std::move(map));
  throw Error("unknown segmentation back end '" + c.backend + "' (ground-truth, files, opencv-dnn)");
}

}  // namespace sylva::fusion
