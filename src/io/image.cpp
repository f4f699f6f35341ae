#include "sylva/io/image.hpp"

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <png.h>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"

namespace sylva::io {
namespace {

void png_to_string(png_structp png, png_bytep data, png_size_t length) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), length);
}
void png_flush_noop(png_structp) {}

struct PngReadSource {
  const std::string* bytes;
  std::size_t pos = 0;
};
void png_from_string(png_structp png, png_bytep out, png_size_t length) {
  auto* src = static_cast<PngReadSource*>(png_get_io_ptr(png));
  if (src->pos + length > src->bytes->size()) png_error(png, "file is truncated");
  std::memcpy(out, src->bytes->data() + src->pos, length);
  src->pos += length;
}

// libpng reports errors by longjmp; the message is kept here and thrown after.
void png_error_fn(png_structp png, png_const_charp msg) {
  auto* text = static_cast<std::string*>(png_get_error_ptr(png));
  *text = msg;
  png_longjmp(png, 1);
}
void png_warning_fn(png_structp, png_const_charp) {}

}  // namespace

void write_png(const std::string& path, const Image8& image) {
  if (image.width <= 0 || image.height <= 0 || image.channels < 1 || image.channels > 4 ||
      image.data.size() != std::size_t(image.width) * image.height * image.channels)
    throw Error("image dimensions do not match its data", path);
  std::string out, err;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, png_error_fn, png_warning_fn);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) throw Error("libpng: out of memory", path);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error("cannot encode PNG: " + err, path);
  }
  static const int color_type[] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                   PNG_COLOR_TYPE_RGBA};
  png_set_write_fn(png, &out, png_to_string, png_flush_noop);
  png_set_IHDR(png, info, image.width, image.height, 8, color_type[image.channels], PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 6);
  png_write_info(png, info);
  const std::size_t stride = std::size_t(image.width) * image.channels;
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, const_cast<png_bytep>(image.data.data() + y * stride));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  write_file_atomic(path, out);
}

Image8 read_png(const std::string& path) {
  const std::string bytes = read_file(path);
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0)
    throw Error("not a PNG file (bad signature)", path);
  std::string err;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, png_error_fn, png_warning_fn);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) throw Error("libpng: out of memory", path);
  Image8 img;
  std::vector<png_bytep> rows;  // declared before setjmp: a longjmp must not skip destructors
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error("cannot decode PNG: " + err, path);
  }
  PngReadSource src{&bytes};
  png_set_read_fn(png, &src, png_from_string);
  png_read_info(png, info);
  png_set_strip_16(png);
  png_set_packing(png);
  if (png_get_color_type(png, info) == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (png_get_color_type(png, info) == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8)
    png_set_expand_gray_1_2_4_to_8(png);
  png_read_update_info(png, info);
  img.width = int(png_get_image_width(png, info));
  img.height = int(png_get_image_height(png, info));
  img.channels = int(png_get_channels(png, info));
  if (std::size_t(img.width) * img.height > (std::size_t(1) << 28)) png_error(png, "image too large");
  const std::size_t stride = png_get_rowbytes(png, info);
  img.data.resize(stride * img.height);
  rows.resize(img.height);
  for (int y = 0; y < img.height; ++y) rows[y] = img.data.data() + y * stride;
  png_read_image(png, rows.data());
  png_destroy_read_struct(&png, &info, nullptr);
  return img;
}

namespace {
template <class T>
void write_npy_impl(const std::string& path, const std::vector<T>& values, int rows, int cols, const char* descr) {
  if (rows < 0 || cols < 0 || values.size() != std::size_t(rows) * cols)
    throw Error("npy: values do not match the shape", path);
  std::string header = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (" +
                       std::to_string(rows) + ", " + std::to_string(cols) + "), }";
  // Magic (6) + version (2) + header length (2) + header, padded with spaces to 64 bytes, ending '\n'.
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string out = "\x93NUMPY";
  out += char(1);
  out += char(0);
  out += char(header.size() & 0xff);
  out += char(header.size() >> 8);
  out += header;
  out.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  write_file_atomic(path, out);
}
}  // namespace

void write_npy(const std::string& path, const std::vector<float>& values, int rows, int cols) {
  write_npy_impl(path, values, rows, cols, "<f4");
}
void write_npy(const std::string& path, const std::vector<std::uint8_t>& values, int rows, int cols) {
  write_npy_impl(path, values, rows, cols, "|u1");
}

std::vector<float> read_npy(const std::string& path, int rows, int cols) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot open", path);
  char magic[8];
  f.read(magic, 8);
  if (!f || std::memcmp(magic, "\x93NUMPY", 6) != 0) throw Error("not a .npy file", path);
  unsigned char len[2];
  f.read(reinterpret_cast<char*>(len), 2);
  std::string header(std::size_t(len[0] | (len[1] << 8)), '\0');
  f.read(header.data(), std::streamsize(header.size()));
  const bool f4 = header.find("'<f4'") != std::string::npos, u1 = header.find("'|u1'") != std::string::npos;
  if (!f || (!f4 && !u1) || header.find("'fortran_order': False") == std::string::npos)
    throw Error("unsupported .npy layout (float32 or uint8, C order)", path);
  const std::size_t n = std::size_t(rows) * std::size_t(cols);
  std::vector<float> out(n);
  if (f4) {
    f.read(reinterpret_cast<char*>(out.data()), std::streamsize(n * 4));
  } else {
    std::vector<std::uint8_t> b(n);
    f.read(reinterpret_cast<char*>(b.data()), std::streamsize(n));
    for (std::size_t i = 0; i < n; ++i) out[i] = b[i];
  }
  if (!f) throw Error("truncated .npy raster (expected " + std::to_string(rows) + "x" + std::to_string(cols) + ")", path);
  return out;
}

}  // namespace sylva::io
