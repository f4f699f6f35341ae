#pragma once
// 8-bit PNG images (libpng) and NumPy .npy rasters: camera images, class
// images, grid layers and ground-truth rasters.
#include <cstdint>
#include <string>
#include <vector>

namespace sylva::io {

struct Image8 {
  int width = 0, height = 0, channels = 0;  // 1 = gray / class ids, 3 = RGB, 4 = RGBA
  std::vector<std::uint8_t> data;           // row-major, interleaved channels
};

// Atomic; throws sylva::Error on bad dimensions or I/O failure.
void write_png(const std::string& path, const Image8& image);
// 8-bit gray, gray+alpha, RGB or RGBA (palette and 16-bit are converted to 8-bit).
Image8 read_png(const std::string& path);

// A float32 C-order 2-D array in NumPy's .npy v1.0 format (rows, cols); atomic.
void write_npy(const std::string& path, const std::vector<float>& values, int rows, int cols);
void write_npy(const std::string& path, const std::vector<std::uint8_t>& values, int rows, int cols);
// A float32 or uint8 2-D .npy (C order) of the expected shape, as floats; throws sylva::Error naming the file.
std::vector<float> read_npy(const std::string& path, int rows, int cols);

}  // namespace sylva::io
