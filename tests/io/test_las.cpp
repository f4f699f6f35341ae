// LAS reader tests: real forest files (counts, classes, extra bytes, bounds, an
// independent raw parse), synthetic files written byte by byte from the LAS 1.4
// R15 layout for every supported format, and corrupted copies.
#include "sylva/io/las.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva_testing.hpp"

namespace {

using sylva::Error;
using sylva::io::CloudFile;
using sylva::io::read_las;
using sylva::io::read_las_memory;
namespace st = sylva::testing;

// ---- tiny independent little-endian codec (deliberately not ByteReader) ----

template <class T>
T get(const std::string& b, std::size_t at) {
  static_assert(sizeof(T) <= 8);
  std::uint64_t u = 0;
  for (std::size_t k = 0; k < sizeof(T); ++k) u |= std::uint64_t(static_cast<unsigned char>(b.at(at + k))) << (8 * k);
  if constexpr (std::is_same_v<T, double>) {
    return std::bit_cast<double>(u);
  } else if constexpr (std::is_same_v<T, float>) {
    return std::bit_cast<float>(static_cast<std::uint32_t>(u));
  } else {
    using U = std::make_unsigned_t<T>;
    return static_cast<T>(static_cast<U>(u));
  }
}

template <class T>
void put(std::string& out, T v) {
  std::uint64_t u;
  if constexpr (std::is_same_v<T, double>) {
    u = std::bit_cast<std::uint64_t>(v);
  } else if constexpr (std::is_same_v<T, float>) {
    u = std::bit_cast<std::uint32_t>(v);
  } else {
    u = static_cast<std::uint64_t>(static_cast<std::make_unsigned_t<T>>(v));
  }
  for (std::size_t k = 0; k < sizeof(T); ++k) out.push_back(static_cast<char>((u >> (8 * k)) & 0xFF));
}

template <class T>
void poke(std::string& b, std::size_t at, T v) {
  std::string tmp;
  put(tmp, v);
  b.replace(at, tmp.size(), tmp);
}

void put_text(std::string& out, const std::string& s, std::size_t width) {
  std::string f = s.substr(0, width);
  f.resize(width, '\0');
  out += f;
}

// ---- synthetic LAS writer, straight from the spec tables ----

struct SynthPoint {
  std::int32_t X = 0, Y = 0, Z = 0;
  std::uint16_t intensity = 0;
  std::uint8_t return_number = 1, number_of_returns = 1;
  std::uint8_t classification = 0;
  std::int16_t scan_angle = 0;  // formats 0-5: int8 degrees; 6-8: 0.006 degree units
  std::uint8_t user_data = 0;
  std::uint16_t point_source_id = 0;
  double gps = 0.0;
  std::uint16_t red = 0, green = 0, blue = 0, nir = 0;
  std::string extra;  // bytes after the base record
};

struct ExtraDesc {
  std::uint8_t type = 0;
  std::uint8_t options = 0;
  std::string name;
  std::array<double, 3> scale{0, 0, 0}, offset{0, 0, 0};
  std::array<std::uint64_t, 3> no_data_bits{0, 0, 0};
};

struct Synth {
  std::uint8_t minor = 4;
  std::uint8_t format = 6;
  bool legacy_count_zero = false;  // 1.4: legacy uint32 count 0, 64-bit count holds it
  std::array<double, 3> scale{0.001, 0.01, 0.0025};
  std::array<double, 3> offset{500000.0, 4000000.0, -10.0};
  std::vector<ExtraDesc> extra_desc;  // written as a LASF_Spec/4 VLR when non-empty
  std::size_t extra_bytes = 0;        // per record, beyond the base size
  std::vector<SynthPoint> points;
};

std::size_t base_size(int format) {
  constexpr std::array<std::size_t, 9> sizes = {20, 28, 26, 34, 0, 0, 30, 36, 38};
  return sizes.at(format);
}

std::string make_las(const Synth& s) {
  const std::size_t header_size = s.minor >= 4 ? 375 : s.minor == 3 ? 235 : 227;
  const std::size_t record_length = base_size(s.format) + s.extra_bytes;
  std::string vlrs;
  std::uint32_t n_vlrs = 0;
  {
    // An unrelated VLR first, as real files have (projection), so the walk is exercised.
    ++n_vlrs;
    put<std::uint16_t>(vlrs, 0);
    put_text(vlrs, "sylva_test", 16);
    put<std::uint16_t>(vlrs, 1234);
    put<std::uint16_t>(vlrs, 5);
    put_text(vlrs, "filler", 32);
    vlrs += "hello";
  }
  if (!s.extra_desc.empty()) {
    ++n_vlrs;
    put<std::uint16_t>(vlrs, 0);
    put_text(vlrs, "LASF_Spec", 16);
    put<std::uint16_t>(vlrs, 4);
    put<std::uint16_t>(vlrs, static_cast<std::uint16_t>(192 * s.extra_desc.size()));
    put_text(vlrs, "extra bytes", 32);
    for (const ExtraDesc& d : s.extra_desc) {
      const std::size_t start = vlrs.size();
      put<std::uint16_t>(vlrs, 0);  // reserved
      put<std::uint8_t>(vlrs, d.type);
      put<std::uint8_t>(vlrs, d.options);
      put_text(vlrs, d.name, 32);
      put_text(vlrs, "", 4);                        // unused
      for (auto b : d.no_data_bits) put(vlrs, b);   // no_data[3] at 40
      put_text(vlrs, "", 48);                       // min[3], max[3]
      for (double v : d.scale) put(vlrs, v);        // at 112
      for (double v : d.offset) put(vlrs, v);       // at 136
      put_text(vlrs, "descr", 32);
      EXPECT_EQ(vlrs.size() - start, 192u);
    }
  }
  const std::size_t point_offset = header_size + vlrs.size();
  const std::uint64_t n = s.points.size();

  std::string b;
  b += "LASF";
  put<std::uint16_t>(b, 7);   // file source id
  put<std::uint16_t>(b, 0);   // global encoding
  put_text(b, "", 16);        // GUID
  put<std::uint8_t>(b, 1);
  put<std::uint8_t>(b, s.minor);
  put_text(b, "SYNTH SYSTEM  ", 32);
  put_text(b, "sylva test writer", 32);
  put<std::uint16_t>(b, 100);   // day
  put<std::uint16_t>(b, 2024);  // year
  put<std::uint16_t>(b, static_cast<std::uint16_t>(header_size));
  put<std::uint32_t>(b, static_cast<std::uint32_t>(point_offset));
  put<std::uint32_t>(b, n_vlrs);
  put<std::uint8_t>(b, s.format);
  put<std::uint16_t>(b, static_cast<std::uint16_t>(record_length));
  put<std::uint32_t>(b, s.legacy_count_zero ? 0u : static_cast<std::uint32_t>(n));
  for (int k = 0; k < 5; ++k) put<std::uint32_t>(b, 0);  // legacy points by return
  for (double v : s.scale) put(b, v);
  for (double v : s.offset) put(b, v);
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const SynthPoint& p : s.points) {
    const std::array<std::int32_t, 3> raw{p.X, p.Y, p.Z};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], raw[k] * s.scale[k] + s.offset[k]);
      hi[k] = std::max(hi[k], raw[k] * s.scale[k] + s.offset[k]);
    }
  }
  for (int k = 0; k < 3; ++k) {
    put(b, hi[k]);
    put(b, lo[k]);
  }
  EXPECT_EQ(b.size(), 227u);
  if (s.minor >= 3) put<std::uint64_t>(b, 0);  // start of waveform data packet record
  if (s.minor >= 4) {
    put<std::uint64_t>(b, 0);  // start of first EVLR
    put<std::uint32_t>(b, 0);  // number of EVLRs
    put<std::uint64_t>(b, n);  // number of point records (64-bit)
    for (int k = 0; k < 15; ++k) put<std::uint64_t>(b, 0);
  }
  EXPECT_EQ(b.size(), header_size);
  b += vlrs;
  EXPECT_EQ(b.size(), point_offset);

  const int f = s.format;
  for (const SynthPoint& p : s.points) {
    const std::size_t start = b.size();
    put(b, p.X);
    put(b, p.Y);
    put(b, p.Z);
    put(b, p.intensity);
    if (f < 6) {
      put<std::uint8_t>(b, static_cast<std::uint8_t>(p.return_number | (p.number_of_returns << 3) | 0x40));
      put<std::uint8_t>(b, static_cast<std::uint8_t>(p.classification | 0x80));  // withheld flag set: must be masked
      put<std::int8_t>(b, static_cast<std::int8_t>(p.scan_angle));
      put(b, p.user_data);
      put(b, p.point_source_id);
      if (f == 1 || f == 3) put(b, p.gps);
      if (f == 2 || f == 3) {
        put(b, p.red);
        put(b, p.green);
        put(b, p.blue);
      }
    } else {
      put<std::uint8_t>(b, static_cast<std::uint8_t>(p.return_number | (p.number_of_returns << 4)));
      put<std::uint8_t>(b, 0xA5);  // flags, channel, scan direction, edge: must not leak anywhere
      put(b, p.classification);
      put(b, p.user_data);
      put(b, p.scan_angle);
      put(b, p.point_source_id);
      put(b, p.gps);
      if (f == 7 || f == 8) {
        put(b, p.red);
        put(b, p.green);
        put(b, p.blue);
      }
      if (f == 8) put(b, p.nir);
    }
    EXPECT_EQ(b.size() - start, base_size(f));
    std::string extra = p.extra;
    extra.resize(s.extra_bytes, '\0');
    b += extra;
  }
  return b;
}

std::vector<SynthPoint> sample_points() {
  std::vector<SynthPoint> pts(3);
  pts[0] = {1000, -2000, 400, 65535, 1, 3, 2, -15, 7, 11, 300000.25, 65535, 0, 1234, 999, ""};
  pts[1] = {-2147483647 - 1, 2147483647, 0, 0, 2, 3, 5, 0, 0, 65535, 300000.0, 1, 2, 3, 4, ""};
  pts[2] = {0, 0, -4000, 17, 7, 7, 31, 90, 255, 42, 300001.5, 10, 20, 30, 40, ""};
  return pts;
}

const sylva::ExtraField& extra_of(const CloudFile& f, const std::string& name) {
  const sylva::ExtraField* e = f.cloud.extra(name);
  if (!e) throw std::runtime_error("missing extra " + name);
  return *e;
}

std::string header_value(const CloudFile& f, const std::string& key) {
  for (const auto& [k, v] : f.header)
    if (k == key) return v;
  return "<absent>";
}

std::size_t count_equal(const std::vector<double>& v, double x) {
  return static_cast<std::size_t>(std::count(v.begin(), v.end(), x));
}

// Checks every standard field of `pts` against what the reader produced.
void expect_points(const Synth& s, const CloudFile& f) {
  const auto& c = f.cloud;
  ASSERT_EQ(c.size(), s.points.size());
  ASSERT_NO_THROW(c.check_consistent());
  const bool legacy = s.format < 6;
  const bool gps = s.format != 0 && s.format != 2;
  const bool rgb = s.format == 2 || s.format == 3 || s.format == 7 || s.format == 8;
  EXPECT_EQ(c.has_time(), gps);
  EXPECT_EQ(c.extra("red") != nullptr, rgb);
  EXPECT_EQ(c.extra("nir") != nullptr, s.format == 8);
  EXPECT_FALSE(c.has_label()) << "ASPRS classes are not sylva class ids";
  double t0 = std::numeric_limits<double>::infinity();
  for (const auto& p : s.points) t0 = std::min(t0, p.gps);
  if (gps) { EXPECT_DOUBLE_EQ(c.stamp, t0); }
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    SCOPED_TRACE("point " + std::to_string(i));
    const SynthPoint& p = s.points[i];
    EXPECT_DOUBLE_EQ(c.xyz[i].x(), p.X * s.scale[0] + s.offset[0]);
    EXPECT_DOUBLE_EQ(c.xyz[i].y(), p.Y * s.scale[1] + s.offset[1]);
    EXPECT_DOUBLE_EQ(c.xyz[i].z(), p.Z * s.scale[2] + s.offset[2]);
    EXPECT_EQ(c.intensity[i], p.intensity);
    EXPECT_EQ(extra_of(f, "classification").values[i], p.classification);
    EXPECT_EQ(extra_of(f, "return_number").values[i], p.return_number);
    EXPECT_EQ(extra_of(f, "number_of_returns").values[i], p.number_of_returns);
    EXPECT_EQ(extra_of(f, "user_data").values[i], p.user_data);
    EXPECT_EQ(extra_of(f, "point_source_id").values[i], p.point_source_id);
    EXPECT_NEAR(extra_of(f, "scan_angle").values[i], legacy ? p.scan_angle : p.scan_angle * 0.006, 1e-12);
    if (gps) { EXPECT_NEAR(c.time[i] + c.stamp, p.gps, 1e-6); }
    if (rgb) {
      EXPECT_EQ(extra_of(f, "red").values[i], p.red);
      EXPECT_EQ(extra_of(f, "green").values[i], p.green);
      EXPECT_EQ(extra_of(f, "blue").values[i], p.blue);
    }
    if (s.format == 8) { EXPECT_EQ(extra_of(f, "nir").values[i], p.nir); }
  }
  EXPECT_EQ(f.format, "LAS 1." + std::to_string(s.minor) + " point format " + std::to_string(s.format));
  EXPECT_EQ(header_value(f, "points"), std::to_string(s.points.size()));
  EXPECT_EQ(header_value(f, "generating_software"), "sylva test writer");
  EXPECT_EQ(header_value(f, "system_identifier"), "SYNTH SYSTEM");
}

// Reads `bytes` expecting a sylva::Error whose message holds `needle` and whose context is `src`.
void expect_error(const std::string& bytes, const std::string& needle, const std::string& src = "mem.las") {
  try {
    read_las_memory(bytes, src);
    ADD_FAILURE() << "expected an error containing '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << "message: " << e.message();
    EXPECT_EQ(e.context(), src);
  }
}

void expect_file_error(const std::string& path, const std::string& needle) {
  try {
    read_las(path);
    ADD_FAILURE() << "expected an error containing '" << needle << "' for " << path;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << "message: " << e.message();
    EXPECT_EQ(e.context(), path);
  }
}

// ---- real files ----

// Header facts read by the test's own parse, to check the reader against.
struct RawHeader {
  std::uint32_t point_offset;
  std::uint16_t record_length;
  std::uint32_t count;
  std::array<double, 3> scale, offset, min, max;
};

RawHeader raw_header(const std::string& b) {
  RawHeader h{};
  h.point_offset = get<std::uint32_t>(b, 96);
  h.record_length = get<std::uint16_t>(b, 105);
  h.count = get<std::uint32_t>(b, 107);
  for (int k = 0; k < 3; ++k) {
    h.scale[k] = get<double>(b, 131 + 8 * k);
    h.offset[k] = get<double>(b, 155 + 8 * k);
    h.max[k] = get<double>(b, 179 + 16 * k);
    h.min[k] = get<double>(b, 187 + 16 * k);
  }
  return h;
}

void expect_bounds_match_header(const std::string& rel) {
  const std::string path = st::data(rel).string();
  const RawHeader h = raw_header(st::slurp(path));
  const CloudFile f = read_las(path);
  const auto b = sylva::bounds(f.cloud);
  ASSERT_TRUE(b.has_value());
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(b->min[k], h.min[k], h.scale[k] + 1e-9) << rel << " axis " << k;
    EXPECT_NEAR(b->max[k], h.max[k], h.scale[k] + 1e-9) << rel << " axis " << k;
  }
}

TEST(LasReal, MixedConiferCountsClassesAndTreeId) {
  SYLVA_REQUIRE_DATA("forest/lidR_MixedConifer.las");
  const std::string path = st::data("forest/lidR_MixedConifer.las").string();
  const CloudFile f = read_las(path);
  ASSERT_EQ(f.cloud.size(), 37657u);
  EXPECT_EQ(f.format, "LAS 1.2 point format 1");
  EXPECT_EQ(count_equal(extra_of(f, "classification").values, 2.0), 5820u);
  EXPECT_TRUE(f.cloud.has_time());
  EXPECT_TRUE(f.cloud.has_intensity());
  EXPECT_EQ(header_value(f, "extra_bytes"), "treeID");
  EXPECT_EQ(header_value(f, "record_length"), "36");
  EXPECT_EQ(header_value(f, "generating_software"), "las2las (version 171231)");
  EXPECT_EQ(header_value(f, "scale"), "0.01 0.01 0.01");
  EXPECT_EQ(header_value(f, "offset"), "0 0 0") << "the file stores -0";

  // treeID: a double per point at byte 28; lidR writes no_data (DBL_MAX) for
  // points outside any tree, which the reader turns into NaN.
  const auto& tree = extra_of(f, "treeID").values;
  const std::string bytes = st::slurp(path);
  const RawHeader h = raw_header(bytes);
  std::size_t raw_no_tree = 0;
  for (std::size_t i = 0; i < h.count; ++i)
    raw_no_tree += get<double>(bytes, h.point_offset + i * h.record_length + 28) == std::numeric_limits<double>::max();
  std::size_t nan = 0, ids_seen = 0;
  std::vector<bool> seen(1000, false);
  for (double v : tree) {
    if (std::isnan(v)) {
      ++nan;
      continue;
    }
    ASSERT_EQ(v, std::round(v)) << "tree ids are integers";
    ASSERT_GE(v, 1.0);
    ASSERT_LE(v, 999.0);
    if (!seen[static_cast<std::size_t>(v)]) ++ids_seen;
    seen[static_cast<std::size_t>(v)] = true;
  }
  EXPECT_EQ(nan, raw_no_tree);
  EXPECT_GT(nan, 0u);
  EXPECT_LT(nan, tree.size() / 2);
  EXPECT_GT(ids_seen, 50u) << "a mixed conifer plot has many segmented trees";
}

TEST(LasReal, MegaplotCountsAndGpsTime) {
  SYLVA_REQUIRE_DATA("forest/lidR_Megaplot.las");
  const CloudFile f = read_las(st::data("forest/lidR_Megaplot.las").string());
  ASSERT_EQ(f.cloud.size(), 81590u);
  EXPECT_EQ(f.format, "LAS 1.2 point format 1");
  EXPECT_EQ(count_equal(extra_of(f, "classification").values, 2.0), 7389u);
  ASSERT_TRUE(f.cloud.has_time());
  // GPS week seconds: the stamp is the earliest, offsets span a few minutes.
  EXPECT_GT(f.cloud.stamp, 0.0);
  const float span = *std::max_element(f.cloud.time.begin(), f.cloud.time.end());
  EXPECT_EQ(*std::min_element(f.cloud.time.begin(), f.cloud.time.end()), 0.0f);
  EXPECT_GT(span, 1.0f);
  EXPECT_LT(span, 3600.0f);
  for (double a : extra_of(f, "scan_angle").values) ASSERT_LE(std::abs(a), 90.0);
  for (double r : extra_of(f, "return_number").values) ASSERT_TRUE(r >= 0 && r <= 7);
  EXPECT_EQ(f.cloud.extra("treeID"), nullptr);
  EXPECT_EQ(f.cloud.extra("red"), nullptr);
}

TEST(LasReal, PinePlotFormat0) {
  SYLVA_REQUIRE_DATA("forest/TreeLS_pine_plot.las");
  const CloudFile f = read_las(st::data("forest/TreeLS_pine_plot.las").string());
  ASSERT_EQ(f.cloud.size(), 114024u);
  EXPECT_EQ(f.format, "LAS 1.2 point format 0");
  EXPECT_FALSE(f.cloud.has_time()) << "format 0 has no GPS time";
  EXPECT_EQ(header_value(f, "generating_software"), "rlas R package");
  EXPECT_EQ(header_value(f, "scale"), "0.0001 0.0001 0.0001");
  // A 10 x 10 m terrestrial plot.
  const auto b = sylva::bounds(f.cloud);
  ASSERT_TRUE(b.has_value());
  EXPECT_NEAR(b->max.x() - b->min.x(), 10.0, 0.1);
  EXPECT_NEAR(b->max.y() - b->min.y(), 10.0, 0.1);
}

TEST(LasReal, BoundsMatchHeader) {
  for (const char* rel : {"forest/lidR_MixedConifer.las", "forest/lidR_Megaplot.las", "forest/TreeLS_pine_plot.las"}) {
    if (!std::filesystem::exists(st::data(rel))) GTEST_SKIP() << "shared data not found: " << st::data(rel);
    SCOPED_TRACE(rel);
    expect_bounds_match_header(rel);
  }
}

TEST(LasReal, PointsMatchIndependentParse) {
  SYLVA_REQUIRE_DATA("forest/lidR_Megaplot.las");
  const std::string path = st::data("forest/lidR_Megaplot.las").string();
  const std::string b = st::slurp(path);
  const RawHeader h = raw_header(b);
  const CloudFile f = read_las(path);
  ASSERT_EQ(f.cloud.size(), h.count);
  for (std::size_t i : {std::size_t{0}, std::size_t{1}, std::size_t{12345}, std::size_t{h.count - 1}}) {
    SCOPED_TRACE("point " + std::to_string(i));
    const std::size_t p = h.point_offset + i * h.record_length;
    for (int k = 0; k < 3; ++k)
      EXPECT_DOUBLE_EQ(f.cloud.xyz[i][k], get<std::int32_t>(b, p + 4 * k) * h.scale[k] + h.offset[k]);
    EXPECT_EQ(f.cloud.intensity[i], get<std::uint16_t>(b, p + 12));
    EXPECT_EQ(extra_of(f, "classification").values[i], get<std::uint8_t>(b, p + 15) & 31);
    EXPECT_EQ(extra_of(f, "scan_angle").values[i], get<std::int8_t>(b, p + 16));
    EXPECT_NEAR(f.cloud.stamp + f.cloud.time[i], get<double>(b, p + 20), 1e-4);
  }
  // Spot values from the first record (decoded by hand from its bytes).
  EXPECT_NEAR(f.cloud.xyz[0].x(), 684992.16, 1e-6);
  EXPECT_NEAR(f.cloud.xyz[0].y(), 5018006.92, 1e-6);
  EXPECT_NEAR(f.cloud.xyz[0].z(), 17.30, 1e-6);
}

// ---- synthetic files ----

TEST(LasSynth, Version13Format2Rgb) {
  Synth s;
  s.minor = 3;
  s.format = 2;
  s.points = sample_points();
  expect_points(s, read_las_memory(make_las(s), "synth.las"));
}

TEST(LasSynth, Version13Format3GpsRgb) {
  Synth s;
  s.minor = 3;
  s.format = 3;
  s.points = sample_points();
  expect_points(s, read_las_memory(make_las(s), "synth.las"));
}

TEST(LasSynth, Version12Format0And1) {
  for (std::uint8_t fmt : {0, 1}) {
    Synth s;
    s.minor = 2;
    s.format = fmt;
    s.points = sample_points();
    SCOPED_TRACE(int(fmt));
    expect_points(s, read_las_memory(make_las(s), "synth.las"));
  }
}

TEST(LasSynth, Version14Format6LegacyCountZero) {
  Synth s;
  s.minor = 4;
  s.format = 6;
  s.legacy_count_zero = true;
  s.points = sample_points();
  s.points[0].classification = 200;  // > 31: formats 6+ keep the full byte
  s.points[0].return_number = 15;
  s.points[0].number_of_returns = 15;
  s.points[1].scan_angle = -30000;  // -180 degrees
  s.points[2].scan_angle = 15000;   // +90 degrees
  const std::string bytes = make_las(s);
  ASSERT_EQ(get<std::uint32_t>(bytes, 107), 0u);
  ASSERT_EQ(get<std::uint64_t>(bytes, 247), 3u);
  const CloudFile f = read_las_memory(bytes, "synth.las");
  expect_points(s, f);
  EXPECT_NEAR(extra_of(f, "scan_angle").values[1], -180.0, 1e-9);
  EXPECT_NEAR(extra_of(f, "scan_angle").values[2], 90.0, 1e-9);
}

TEST(LasSynth, Version14Format7Rgb) {
  Synth s;
  s.minor = 4;
  s.format = 7;
  s.points = sample_points();
  expect_points(s, read_las_memory(make_las(s), "synth.las"));
}

TEST(LasSynth, Version14Format8Nir) {
  Synth s;
  s.minor = 4;
  s.format = 8;
  s.legacy_count_zero = true;
  s.points = sample_points();
  expect_points(s, read_las_memory(make_las(s), "synth.las"));
}

TEST(LasSynth, ZeroPoints) {
  Synth s;
  s.format = 7;
  const CloudFile f = read_las_memory(make_las(s), "empty.las");
  EXPECT_TRUE(f.cloud.empty());
  EXPECT_NO_THROW(f.cloud.check_consistent());
  EXPECT_EQ(header_value(f, "points"), "0");
}

TEST(LasSynth, ExtraBytesTypesScaleOffsetNoData) {
  Synth s;
  s.minor = 4;
  s.format = 6;
  // Layout after the 30-byte base: u16 "height" (scale 0.01, offset 100), 2
  // opaque bytes, i8 "tilt", float "reflect", i32 "id" with no_data -1,
  // double "classification" (collides with a standard extra, gets renamed).
  ExtraDesc height{3, 0x08 | 0x10, "height", {0.01, 0, 0}, {100.0, 0, 0}, {}};
  ExtraDesc opaque{0, 2, "pad", {}, {}, {}};
  ExtraDesc tilt{2, 0, "tilt", {}, {}, {}};
  ExtraDesc reflect{9, 0, "reflect", {}, {}, {}};
  ExtraDesc id{6, 0x01, "id", {}, {}, {static_cast<std::uint64_t>(std::int64_t{-1}), 0, 0}};
  ExtraDesc dup{10, 0, "classification", {}, {}, {}};
  s.extra_desc = {height, opaque, tilt, reflect, id, dup};
  s.extra_bytes = 2 + 2 + 1 + 4 + 4 + 8;
  s.points = sample_points();
  const std::array<std::uint16_t, 3> h_raw{0, 12345, 65535};
  const std::array<std::int8_t, 3> tilt_raw{-128, 0, 127};
  const std::array<float, 3> refl{0.5f, -1.25f, 3e8f};
  const std::array<std::int32_t, 3> id_raw{-1, 7, 2147483647};
  const std::array<double, 3> dup_raw{1.5, -2.0, 1e300};
  for (std::size_t i = 0; i < 3; ++i) {
    std::string& e = s.points[i].extra;
    put(e, h_raw[i]);
    e += "\xEE\xEE";
    put(e, tilt_raw[i]);
    put(e, refl[i]);
    put(e, id_raw[i]);
    put(e, dup_raw[i]);
  }
  const CloudFile f = read_las_memory(make_las(s), "synth.las");
  expect_points(s, f);
  EXPECT_EQ(header_value(f, "extra_bytes"), "height tilt reflect id classification_2");
  EXPECT_EQ(f.cloud.extra("pad"), nullptr) << "undocumented bytes are skipped";
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_NEAR(extra_of(f, "height").values[i], h_raw[i] * 0.01 + 100.0, 1e-9);
    EXPECT_EQ(extra_of(f, "tilt").values[i], tilt_raw[i]);
    EXPECT_EQ(extra_of(f, "reflect").values[i], static_cast<double>(refl[i]));
    EXPECT_EQ(extra_of(f, "classification_2").values[i], dup_raw[i]);
  }
  EXPECT_TRUE(std::isnan(extra_of(f, "id").values[0])) << "no_data becomes NaN";
  EXPECT_EQ(extra_of(f, "id").values[1], 7.0);
  EXPECT_EQ(extra_of(f, "id").values[2], 2147483647.0);
  // The standard classification is untouched by the colliding extra-bytes name.
  EXPECT_EQ(extra_of(f, "classification").values[2], 31.0);
}

TEST(LasSynth, DeprecatedArrayExtraBytes) {
  Synth s;
  s.minor = 4;
  s.format = 6;
  // Type 13 = 2 x uint16 (LAS 1.4 R13 arrays), per-element scale.
  s.extra_desc = {ExtraDesc{13, 0x08, "vec", {0.5, 2.0, 0}, {}, {}}};
  s.extra_bytes = 4;
  s.points = sample_points();
  for (std::size_t i = 0; i < 3; ++i) {
    put<std::uint16_t>(s.points[i].extra, static_cast<std::uint16_t>(10 * i));
    put<std::uint16_t>(s.points[i].extra, static_cast<std::uint16_t>(i + 1));
  }
  const CloudFile f = read_las_memory(make_las(s), "synth.las");
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(extra_of(f, "vec_0").values[i], 5.0 * i);
    EXPECT_EQ(extra_of(f, "vec_1").values[i], 2.0 * (i + 1));
  }
}

TEST(LasSynth, UndescribedExtraBytesAreSkipped) {
  Synth s;
  s.minor = 2;
  s.format = 3;
  s.extra_bytes = 6;  // no extra-bytes VLR: just padding to skip over
  s.points = sample_points();
  for (auto& p : s.points) p.extra = "\x01\x02\x03\x04\x05\x06";
  const CloudFile f = read_las_memory(make_las(s), "synth.las");
  expect_points(s, f);
  EXPECT_EQ(header_value(f, "record_length"), "40");
  EXPECT_EQ(header_value(f, "extra_bytes"), "<absent>");
}

TEST(LasSynth, ReadsFromDiskWithPathContext) {
  st::TempDir dir;
  Synth s;
  s.format = 8;
  s.points = sample_points();
  const std::string path = dir.file("synth.las");
  st::spit(path, make_las(s));
  expect_points(s, read_las(path));
}

// ---- corrupted files ----

std::string good_file() {
  Synth s;
  s.minor = 4;
  s.format = 6;
  s.points = sample_points();
  return make_las(s);
}

TEST(LasErrors, TruncatedHeader) {
  std::string b = good_file();
  b.resize(100);
  expect_error(b, "truncated");
  expect_error(b, "LAS public header block");
  expect_error(std::string("LA"), "truncated");
  // A 1.4 file cut inside the 1.4-only header part (64-bit count).
  b = good_file();
  b.resize(260);
  expect_error(b, "truncated");
}

TEST(LasErrors, TruncatedPointBlockRealFile) {
  SYLVA_REQUIRE_DATA("forest/lidR_MixedConifer.las");
  st::TempDir dir;
  const auto src = st::data("forest/lidR_MixedConifer.las");
  const std::string cut = st::truncated_copy(src, 673 + 36 * 1000 + 5, dir, "cut.las");
  expect_file_error(cut, "header says 37657 points of 36 bytes at offset 673, file has 36678 bytes");
  // Cut inside the VLRs: the point data offset now lies past the end.
  const std::string cut_vlr = st::truncated_copy(src, 400, dir, "cut_vlr.las");
  expect_file_error(cut_vlr, "offset to point data 673 is past the end of the file (400 bytes)");
}

TEST(LasErrors, BadMagic) {
  std::string b = good_file();
  b[0] = 'X';
  expect_error(b, "not a LAS file (bad magic)");
  expect_error(std::string(400, '\0'), "bad magic");
}

TEST(LasErrors, OffsetToPointDataPastEnd) {
  std::string b = good_file();
  poke<std::uint32_t>(b, 96, static_cast<std::uint32_t>(b.size() + 1));
  expect_error(b, "offset to point data " + std::to_string(b.size() + 1) + " is past the end");
  poke<std::uint32_t>(b, 96, 100);
  expect_error(b, "lies inside the 375-byte header");
}

TEST(LasErrors, CountPastEnd) {
  std::string b = good_file();
  poke<std::uint64_t>(b, 247, 1000000);
  expect_error(b, "header says 1000000 points of 30 bytes at offset");
  // A lying count near 2^64 must not overflow into a small size.
  poke<std::uint64_t>(b, 247, std::numeric_limits<std::uint64_t>::max());
  expect_error(b, "header says 18446744073709551615 points");
}

TEST(LasErrors, UnsupportedFormats) {
  for (std::uint8_t fmt : {4, 5, 9, 10}) {
    std::string b = good_file();
    b[104] = static_cast<char>(fmt);
    expect_error(b, "unsupported LAS point format " + std::to_string(fmt));
  }
  std::string b = good_file();
  b[104] = 11;
  expect_error(b, "unknown LAS point format 11");
}

TEST(LasErrors, LazCompressed) {
  for (int bit : {0x80, 0x40}) {
    std::string b = good_file();
    b[104] = static_cast<char>(6 | bit);
    expect_error(b, "LAZ compressed");
    expect_error(b, "decompress with laszip");
  }
}

TEST(LasErrors, RecordLengthSmallerThanFormat) {
  std::string b = good_file();
  poke<std::uint16_t>(b, 105, 29);
  expect_error(b, "point record length 29 is smaller than the 30 bytes of point format 6");
}

TEST(LasErrors, ZeroScale) {
  std::string b = good_file();
  poke<double>(b, 139, 0.0);  // y scale
  expect_error(b, "bad coordinate scale/offset in header (scale 0.001 0 0.0025");
}

TEST(LasErrors, BadVersionAndHeaderSize) {
  std::string b = good_file();
  b[24] = 2;
  expect_error(b, "unsupported LAS version 2.4");
  b = good_file();
  poke<std::uint16_t>(b, 94, 227);
  expect_error(b, "LAS 1.4 header size 227");
}

TEST(LasErrors, VlrPastPointData) {
  std::string b = good_file();
  poke<std::uint32_t>(b, 100, 5);  // 1 real VLR, 4 invented
  expect_error(b, "variable length record 2 of 5 runs past the start of point data");
  b = good_file();
  poke<std::uint16_t>(b, 375 + 20, 5000);  // first VLR claims a huge body
  expect_error(b, "variable length record 1 of 1 runs past");
}

TEST(LasErrors, ExtraBytesPastRecord) {
  Synth s;
  s.extra_desc = {ExtraDesc{10, 0, "big", {}, {}, {}}};
  s.extra_bytes = 4;  // a double needs 8
  s.points = sample_points();
  expect_error(make_las(s), "extra-bytes field 'big' (bytes 30..38 of each record) runs past the 34-byte point record");
  s.extra_desc = {ExtraDesc{31, 0, "weird", {}, {}, {}}};
  expect_error(make_las(s), "unknown data type 31");
}

TEST(LasErrors, MissingFile) { expect_file_error("/nonexistent/sylva/x.las", "no such file"); }

// Fuzz-style sweep: every prefix and every single-byte corruption of the header
// and VLRs either reads or throws sylva::Error (run under ASan to catch overreads).
TEST(LasErrors, EveryTruncationAndHeaderByteFlipIsHandled) {
  Synth s;
  s.format = 8;
  s.extra_desc = {ExtraDesc{3, 0x08, "h", {0.1, 0, 0}, {}, {}}};
  s.extra_bytes = 2;
  s.points = sample_points();
  const std::string good = make_las(s);
  for (std::size_t keep = 0; keep < good.size(); ++keep) {
    try {
      read_las_memory(good.substr(0, keep), "cut.las");
      ADD_FAILURE() << "prefix of " << keep << " bytes read without error";
    } catch (const Error&) {
    }
  }
  const std::size_t point_offset = get<std::uint32_t>(good, 96);
  for (std::size_t at = 0; at < point_offset; ++at) {
    for (unsigned char v : {0x00, 0x7F, 0xFF}) {
      std::string b = good;
      b[at] = static_cast<char>(v);
      try {
        const CloudFile f = read_las_memory(b, "flip.las");
        EXPECT_NO_THROW(f.cloud.check_consistent());
      } catch (const Error&) {
      }
    }
  }
}

}  // namespace
