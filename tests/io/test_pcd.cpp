// PCD reader/writer against hand-written bytes: there is no real PCD file in the
// shared data, so every input here is built independently of the reader (the
// LZF stream included, encoded by hand, never by a compressor of ours).
#include "sylva/io/pcd.hpp"
#include "sylva/io/ply.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "sylva/core/error.hpp"
#include "sylva_testing.hpp"

namespace {

using sylva::io::PcdData;
using sylva::io::read_pcd;
using sylva::io::read_pcd_memory;
using sylva::testing::TempDir;

const std::string kSrc = "mem.pcd";

// Little-endian bytes spelled out with shifts, independent of ByteReader / append().
void put_le(std::string& s, std::uint64_t bits, int n) {
  for (int i = 0; i < n; ++i) s.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
}
void put_u8(std::string& s, std::uint8_t v) { put_le(s, v, 1); }
void put_i16(std::string& s, std::int16_t v) { put_le(s, static_cast<std::uint16_t>(v), 2); }
void put_u16(std::string& s, std::uint16_t v) { put_le(s, v, 2); }
void put_u32(std::string& s, std::uint32_t v) { put_le(s, v, 4); }
void put_f32(std::string& s, float v) { put_le(s, std::bit_cast<std::uint32_t>(v), 4); }
void put_f64(std::string& s, double v) { put_le(s, std::bit_cast<std::uint64_t>(v), 8); }

std::string bytes(std::initializer_list<int> b) {
  std::string s;
  for (int v : b) s.push_back(static_cast<char>(v));
  return s;
}

// The Error's message, checking that its context names the source.
std::string error_of(const std::string& data) {
  try {
    read_pcd_memory(data, kSrc);
  } catch (const sylva::Error& e) {
    EXPECT_EQ(e.context(), kSrc) << e.what();
    return e.what();
  }
  return "(no error)";
}

#define EXPECT_PCD_ERROR(data, needle)                                                    \
  do {                                                                                    \
    const std::string msg_ = error_of(data);                                              \
    EXPECT_NE(msg_.find(needle), std::string::npos) << "message: " << msg_ << "\nwanted: " << (needle); \
  } while (0)

std::string header_value(const sylva::io::CloudFile& f, const std::string& key) {
  for (const auto& [k, v] : f.header)
    if (k == key) return v;
  return "(missing)";
}

// The first lines of PCL's pcd_file_format tutorial example, verbatim.
const std::string kPclDocHeader =
    "# .PCD v.7 - Point Cloud Data file format\n"
    "VERSION .7\n"
    "FIELDS x y z rgb\n"
    "SIZE 4 4 4 4\n"
    "TYPE F F F F\n"
    "COUNT 1 1 1 1\n";
const std::string kPclDocPoints =
    "0.93773 0.33763 0 4.2108e+06\n"
    "0.90805 0.35641 0 4.2108e+06\n"
    "0.81915 0.32 0 4.2108e+06\n"
    "0.97192 0.278 0 4.2108e+06\n"
    "0.944 0.29474 0 4.2108e+06\n"
    "0.98111 0.24247 0 4.2108e+06\n"
    "0.93655 0.26143 0 4.2108e+06\n"
    "0.91631 0.27442 0 4.2108e+06\n";

// ---- ascii ------------------------------------------------------------------

TEST(PcdAscii, PclDocumentationExample) {
  // The tutorial's snippet shows 8 of its 213 points; WIDTH/POINTS say 8 here.
  const std::string pcd = kPclDocHeader +
                          "WIDTH 8\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 8\nDATA ascii\n" + kPclDocPoints;
  const auto f = read_pcd_memory(pcd, kSrc);
  const auto& c = f.cloud;
  ASSERT_EQ(c.size(), 8u);
  EXPECT_EQ(f.format, "PCD 0.7 ascii");
  // F4 fields read as the float the text denotes, as a binary file would store it.
  EXPECT_EQ(c.xyz[0].x(), static_cast<double>(0.93773f));
  EXPECT_EQ(c.xyz[0].y(), static_cast<double>(0.33763f));
  EXPECT_EQ(c.xyz[0].z(), 0.0);
  EXPECT_EQ(c.xyz[2].y(), static_cast<double>(0.32f));
  EXPECT_EQ(c.xyz[7].x(), static_cast<double>(0.91631f));
  EXPECT_EQ(c.xyz[7].y(), static_cast<double>(0.27442f));
  // rgb is not a standard field: it is kept as an extra, as its float value.
  const auto* rgb = c.extra("rgb");
  ASSERT_NE(rgb, nullptr);
  ASSERT_EQ(rgb->values.size(), 8u);
  for (double v : rgb->values) EXPECT_EQ(v, 4210800.0);
  EXPECT_FALSE(c.has_intensity());
  EXPECT_FALSE(c.has_time());
  EXPECT_EQ(c.stamp, 0.0);
  EXPECT_EQ(header_value(f, "version"), ".7");
  EXPECT_EQ(header_value(f, "fields"), "x F4, y F4, z F4, rgb F4");
  EXPECT_EQ(header_value(f, "width"), "8");
  EXPECT_EQ(header_value(f, "height"), "1");
  EXPECT_EQ(header_value(f, "viewpoint"), "0 0 0 1 0 0 0");
  EXPECT_EQ(header_value(f, "points"), "8");
  EXPECT_EQ(header_value(f, "data"), "ascii");
}

TEST(PcdAscii, PclDocumentationSnippetAsPrintedIsShort) {
  // Verbatim, the snippet declares 213 points but shows 8: too few lines.
  const std::string pcd = kPclDocHeader +
                          "WIDTH 213\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 213\nDATA ascii\n" + kPclDocPoints;
  EXPECT_PCD_ERROR(pcd, "ascii data has 8 points, POINTS says 213");
}

TEST(PcdAscii, CrlfNanPaddingCountAndOrganised) {
  // Organised 2x2 cloud, CRLF endings, "nan" for no return, a "_" padding
  // field, a COUNT 2 field and integer types.
  const std::string pcd =
      "# written on Windows\r\n"
      "VERSION 0.7\r\n"
      "FIELDS x y z _ intensity normal ring label\r\n"
      "SIZE 4 4 4 1 2 4 2 4\r\n"
      "TYPE F F F U U F U U\r\n"
      "COUNT 1 1 1 1 1 2 1 1\r\n"
      "WIDTH 2\r\n"
      "HEIGHT 2\r\n"
      "POINTS 4\r\n"
      "DATA ascii\r\n"
      "1 2 3 0 100 0.5 -0.5 3 7\r\n"
      "nan nan nan 0 0 0 0 0 0\r\n"
      "\r\n"
      "-1.25\t2.5  -3 9 65535 1 2 31 4000000000\r\n"
      "4 5 6 0 1 +2 -2 0 0\r\n";
  // label is U4 here; 4000000000 does not fit uint16.
  EXPECT_PCD_ERROR(pcd, "field 'label' value 4000000000 at point 2 is not an integer in 0..65535");

  std::string ok = pcd;
  ok.replace(ok.find("4000000000"), 10, "12");
  const auto f = read_pcd_memory(ok, kSrc);
  const auto& c = f.cloud;
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.xyz[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(std::isnan(c.xyz[1].x()) && std::isnan(c.xyz[1].y()) && std::isnan(c.xyz[1].z()));  // kept
  EXPECT_EQ(c.xyz[2], Eigen::Vector3d(-1.25, 2.5, -3));
  EXPECT_EQ(c.xyz[3], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(c.intensity, (std::vector<float>{100, 0, 65535, 1}));
  EXPECT_EQ(c.ring, (std::vector<std::uint16_t>{3, 0, 31, 0}));
  EXPECT_EQ(c.label, (std::vector<std::uint16_t>{7, 0, 12, 0}));
  ASSERT_EQ(c.extras.size(), 2u);  // the padding field is skipped
  EXPECT_EQ(c.extras[0].name, "normal_0");
  EXPECT_EQ(c.extras[1].name, "normal_1");
  EXPECT_EQ(c.extras[0].values, (std::vector<double>{0.5, 0, 1, 2}));
  EXPECT_EQ(c.extras[1].values, (std::vector<double>{-0.5, 0, 2, -2}));
  EXPECT_EQ(header_value(f, "fields"), "x F4, y F4, z F4, _ U1, intensity U2, normal F4[2], ring U2, label U4");
  EXPECT_EQ(header_value(f, "viewpoint"), "0 0 0 1 0 0 0");  // absent: PCL's default
  EXPECT_EQ(f.format, "PCD 0.7 ascii");
}

TEST(PcdAscii, TimeFieldsAndSylvaStamp) {
  const std::string head = "VERSION 0.7\nSIZE 4 4 4 4\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n";
  {  // Ouster "t": uint32 nanoseconds since the scan start, stamp 0.
    const auto c =
        read_pcd_memory("FIELDS x y z t\nTYPE F F F U\n" + head + "0 0 0 0\n1 1 1 1500000\n", kSrc).cloud;
    ASSERT_EQ(c.time.size(), 2u);
    EXPECT_FLOAT_EQ(c.time[1], 0.0015f);
    EXPECT_EQ(c.stamp, 0.0);
  }
  {  // sylva's stamp comment sets the reference time of "time".
    const std::string pcd = "# .PCD v0.7\n# sylva stamp 1700000000.125\nFIELDS x y z time\nTYPE F F F F\n" + head +
                            "0 0 0 0.25\n1 1 1 0.5\n";
    const auto f = read_pcd_memory(pcd, kSrc);
    EXPECT_EQ(f.cloud.stamp, 1700000000.125);
    EXPECT_EQ(f.cloud.time, (std::vector<float>{0.25f, 0.5f}));
    EXPECT_EQ(header_value(f, "stamp"), "1700000000.125");
  }
  {  // "timestamp": absolute seconds, stamp = the earliest.
    const std::string pcd = "FIELDS x y z timestamp\nVERSION 0.7\nSIZE 4 4 4 8\nTYPE F F F F\nWIDTH 2\nHEIGHT 1\n"
                            "POINTS 2\nDATA ascii\n0 0 0 1700000000.75\n1 1 1 1700000000.5\n";
    const auto c = read_pcd_memory(pcd, kSrc).cloud;
    EXPECT_EQ(c.stamp, 1700000000.5);
    EXPECT_EQ(c.time, (std::vector<float>{0.25f, 0.0f}));
  }
}

// ---- binary -----------------------------------------------------------------

TEST(PcdBinary, MixedTypesBuiltByteByByte) {
  // F4 x y z, U1 intensity, I2 offset, U2 ring, 2 bytes of "_" padding,
  // F8 timestamp, F4 COUNT 3 normal: 39-byte records, organised 1 x 2.
  std::string pcd =
      "# .PCD v0.7 - Point Cloud Data file format\n"
      "VERSION 0.7\n"
      "FIELDS x y z intensity offset ring _ timestamp normal\n"
      "SIZE 4 4 4 1 2 2 1 8 4\n"
      "TYPE F F F U I U U F F\n"
      "COUNT 1 1 1 1 1 1 2 1 3\n"
      "WIDTH 1\n"
      "HEIGHT 2\n"
      "VIEWPOINT 1 2 3 1 0 0 0\n"
      "POINTS 2\n"
      "DATA binary\n";
  const std::size_t header_size = pcd.size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // point 0
  put_f32(pcd, 1.5f);
  put_f32(pcd, -2.25f);
  put_f32(pcd, 3.0f);
  put_u8(pcd, 200);
  put_i16(pcd, -300);
  put_u16(pcd, 7);
  put_u8(pcd, 0xAB);
  put_u8(pcd, 0xCD);
  put_f64(pcd, 1700000000.25);
  put_f32(pcd, 0.0f);
  put_f32(pcd, 0.0f);
  put_f32(pcd, 1.0f);
  // point 1: no return
  put_f32(pcd, nan);
  put_f32(pcd, nan);
  put_f32(pcd, nan);
  put_u8(pcd, 0);
  put_i16(pcd, 32767);
  put_u16(pcd, 65535);
  put_u8(pcd, 0xFF);
  put_u8(pcd, 0xFF);
  put_f64(pcd, 1700000000.75);
  put_f32(pcd, 0.5f);
  put_f32(pcd, -0.5f);
  put_f32(pcd, 0.25f);
  ASSERT_EQ(pcd.size() - header_size, 2u * 39u);

  const auto f = read_pcd_memory(pcd, kSrc);
  const auto& c = f.cloud;
  EXPECT_EQ(f.format, "PCD 0.7 binary");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.xyz[0], Eigen::Vector3d(1.5, -2.25, 3.0));
  EXPECT_TRUE(!c.xyz[1].allFinite() && std::isnan(c.xyz[1].x()));
  EXPECT_EQ(c.intensity, (std::vector<float>{200.0f, 0.0f}));
  EXPECT_EQ(c.ring, (std::vector<std::uint16_t>{7, 65535}));
  EXPECT_EQ(c.stamp, 1700000000.25);
  EXPECT_EQ(c.time, (std::vector<float>{0.0f, 0.5f}));
  ASSERT_EQ(c.extras.size(), 4u);
  EXPECT_EQ(c.extras[0].name, "offset");
  EXPECT_EQ(c.extras[0].values, (std::vector<double>{-300, 32767}));
  EXPECT_EQ(c.extras[1].name, "normal_0");
  EXPECT_EQ(c.extras[2].name, "normal_1");
  EXPECT_EQ(c.extras[3].name, "normal_2");
  EXPECT_EQ(c.extras[1].values, (std::vector<double>{0.0, 0.5}));
  EXPECT_EQ(c.extras[2].values, (std::vector<double>{0.0, -0.5}));
  EXPECT_EQ(c.extras[3].values, (std::vector<double>{1.0, 0.25}));
  EXPECT_EQ(header_value(f, "viewpoint"), "1 2 3 1 0 0 0");
  EXPECT_EQ(header_value(f, "height"), "2");
  EXPECT_EQ(header_value(f, "fields"),
            "x F4, y F4, z F4, intensity U1, offset I2, ring U2, _ U1[2], timestamp F8, normal F4[3]");

  // Cut by one byte: an Error naming the shortfall, never a read past the buffer.
  EXPECT_PCD_ERROR(pcd.substr(0, pcd.size() - 1), "file is truncated: binary point data needs 78 bytes");
  EXPECT_PCD_ERROR(pcd.substr(0, header_size), "file is truncated: binary point data");
}

// ---- binary_compressed ------------------------------------------------------

const std::string kXyzRingHeader =
    "VERSION 0.7\nFIELDS x y z ring\nSIZE 4 4 4 2\nTYPE F F F U\nCOUNT 1 1 1 1\n"
    "WIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA binary_compressed\n";

// Decodes (SoA, 56 bytes) to x = 1 1 1 1, y = 2 2 1 0.5, z = 0 0 0 0, ring = 0 1 2 65535.
// Control bytes: < 0x20 literal of ctrl+1 bytes; else len = ctrl>>5 (7: + next byte),
// + 2, and distance = ((ctrl & 0x1f) << 8) + next byte + 1.
const std::string kLzfStream = bytes({
    // x: literal 1.0f, then copy 12 bytes from 4 back (overlapping: distance < length).
    0x03, 0x00, 0x00, 0x80, 0x3F,  //
    0xE0, 0x03, 0x03,              // len 7 + 3 + 2 = 12, distance 3 + 1 = 4
    // y: literal 2.0f, copy it (len 2 + 2 = 4, distance 4), then 1.0f from x
    // (distance 24 from output offset 24), then a literal 0.5f.
    0x03, 0x00, 0x00, 0x00, 0x40,  //
    0x40, 0x03,                    //
    0x40, 0x17,                    //
    0x03, 0x00, 0x00, 0x00, 0x3F,  //
    // z: one literal zero byte, then run-length repeat it 15 times (distance 1).
    0x00, 0x00,        //
    0xE0, 0x06, 0x00,  // len 7 + 6 + 2 = 15
    // ring: an 8-byte literal run.
    0x07, 0x00, 0x00, 0x01, 0x00, 0x02, 0x00, 0xFF, 0xFF,
});

std::string compressed_pcd(std::uint32_t packed, std::uint32_t unpacked, const std::string& stream,
                           const std::string& header = kXyzRingHeader) {
  std::string pcd = header;
  put_u32(pcd, packed);
  put_u32(pcd, unpacked);
  return pcd + stream;
}

TEST(PcdBinaryCompressed, HandEncodedLzfStream) {
  ASSERT_EQ(kLzfStream.size(), 36u);
  const auto f = read_pcd_memory(compressed_pcd(36, 56, kLzfStream), kSrc);
  const auto& c = f.cloud;
  EXPECT_EQ(f.format, "PCD 0.7 binary_compressed");
  EXPECT_EQ(header_value(f, "data"), "binary_compressed");
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.xyz[0], Eigen::Vector3d(1, 2, 0));
  EXPECT_EQ(c.xyz[1], Eigen::Vector3d(1, 2, 0));
  EXPECT_EQ(c.xyz[2], Eigen::Vector3d(1, 1, 0));
  EXPECT_EQ(c.xyz[3], Eigen::Vector3d(1, 0.5, 0));
  EXPECT_EQ(c.ring, (std::vector<std::uint16_t>{0, 1, 2, 65535}));
  EXPECT_TRUE(c.extras.empty());
}

TEST(PcdBinaryCompressed, EmptyCloud) {
  const std::string head =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA binary_compressed\n";
  EXPECT_EQ(read_pcd_memory(compressed_pcd(0, 0, "", head), kSrc).cloud.size(), 0u);
  EXPECT_EQ(read_pcd_memory(head, kSrc).cloud.size(), 0u);
}

TEST(PcdCorrupt, LzfBackReferenceBeforeStart) {
  // A literal byte, then a reference 6 bytes back with only 1 byte decoded.
  EXPECT_PCD_ERROR(compressed_pcd(4, 56, bytes({0x00, 0xAA, 0x20, 0x05})),
                   "back-reference at compressed offset 2 reaches 6 bytes back, before the start of the output");
  // The very first byte a back-reference.
  EXPECT_PCD_ERROR(compressed_pcd(2, 56, bytes({0x20, 0x00})), "before the start of the output");
}

TEST(PcdCorrupt, LzfDecompressedSizeMismatch) {
  // Valid stream without its last literal run: 48 bytes, header says 56.
  EXPECT_PCD_ERROR(compressed_pcd(27, 56, kLzfStream.substr(0, 27)), "LZF: decompressed size 48 differs from the header's 56");
  // One extra literal byte after the full 56: more than the header says.
  const std::string longer = kLzfStream + bytes({0x00, 0x42});
  EXPECT_PCD_ERROR(compressed_pcd(38, 56, longer), "LZF: decompressed size exceeds the header's 56 bytes");
  // A back-reference that would run past the end of the output.
  EXPECT_PCD_ERROR(compressed_pcd(32, 56, kLzfStream.substr(0, 27) + bytes({0x00, 0x00, 0xE0, 0x10, 0x00})),
                   "decompressed size exceeds");
}

TEST(PcdCorrupt, LzfCompressedSizePastEnd) {
  EXPECT_PCD_ERROR(compressed_pcd(37, 56, kLzfStream), "binary_compressed: compressed size 37 runs past the end of the file (36 bytes follow)");
  EXPECT_PCD_ERROR(compressed_pcd(0xFFFFFFFFu, 56, kLzfStream), "runs past the end of the file");
  // Literal run / back-reference cut off inside a consistent compressed size.
  EXPECT_PCD_ERROR(compressed_pcd(3, 56, bytes({0x07, 0x01, 0x02})),
                   "literal run of 8 bytes at compressed offset 0 runs past the end of the compressed data");
  EXPECT_PCD_ERROR(compressed_pcd(6, 56, bytes({0x03, 0, 0, 0, 0, 0xE0})), "back-reference at compressed offset 5 is cut off");
  // Sizes themselves missing.
  EXPECT_PCD_ERROR(kXyzRingHeader + "abc", "file is truncated: binary_compressed compressed size");
}

TEST(PcdCorrupt, LzfUncompressedSizeDisagreesWithPoints) {
  EXPECT_PCD_ERROR(compressed_pcd(36, 57, kLzfStream), "uncompressed size 57 differs from POINTS x point size = 56");
  // A header asking for far more than the stream could ever produce is refused before allocating.
  const std::string huge = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 300000000\nHEIGHT 1\n"
                           "POINTS 300000000\nDATA binary_compressed\n";
  EXPECT_PCD_ERROR(compressed_pcd(4, 3600000000u, bytes({0x00, 0, 0x20, 0}), huge),
                   "4 compressed bytes cannot decompress to 3600000000");
}

// ---- header and ascii corruption ------------------------------------------------

const std::string kGoodAscii =
    "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\n"
    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3 4\n5 6 7 8\n";

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(PcdCorrupt, GoodBaselineReads) { EXPECT_EQ(read_pcd_memory(kGoodAscii, kSrc).cloud.size(), 2u); }

TEST(PcdCorrupt, PointsInconsistentWithWidthTimesHeight) {
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "POINTS 2", "POINTS 3"), "POINTS 3 differs from WIDTH x HEIGHT = 2 x 1");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "HEIGHT 1", "HEIGHT 0"), "POINTS 2 differs from WIDTH x HEIGHT = 2 x 0");
  // A product that would wrap around 2^64 to POINTS is still rejected.
  EXPECT_PCD_ERROR(replaced(replaced(kGoodAscii, "WIDTH 2", "WIDTH 9223372036854775809"), "HEIGHT 1", "HEIGHT 2"),
                   "differs from WIDTH x HEIGHT");
}

TEST(PcdCorrupt, UnknownDataKind) {
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "DATA ascii", "DATA binary_lzma"),
                   "unknown DATA kind 'binary_lzma' (expected ascii, binary or binary_compressed)");
}

TEST(PcdCorrupt, MissingHeaderLine) {
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "WIDTH 2\n", ""), "PCD header has no WIDTH line");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "TYPE F F F F\n", ""), "PCD header has no TYPE line");
  EXPECT_PCD_ERROR(kGoodAscii.substr(0, kGoodAscii.find("DATA")), "PCD header has no DATA line");
  EXPECT_PCD_ERROR("", "PCD header has no VERSION line");
  // COUNT and VIEWPOINT are optional.
  EXPECT_EQ(read_pcd_memory(replaced(replaced(kGoodAscii, "COUNT 1 1 1 1\n", ""), "VIEWPOINT 0 0 0 1 0 0 0\n", ""),
                            kSrc)
                .cloud.size(),
            2u);
}

TEST(PcdCorrupt, AsciiShortLine) {
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "5 6 7 8", "5 6 7"), "ascii line 12 has 3 values, FIELDS and COUNT give 4");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "5 6 7 8\n", ""), "ascii data has 1 points, POINTS says 2");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "5 6 7 8", "5 six 7 8"), "ascii line 12: value 'six' of field 'y' is not a number");
}

TEST(PcdCorrupt, InconsistentFieldDescriptions) {
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "SIZE 4 4 4 4", "SIZE 4 4 4"), "SIZE has 3 values for 4 FIELDS");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "COUNT 1 1 1 1", "COUNT 1 1 1 1 1"), "COUNT has 5 values for 4 FIELDS");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "SIZE 4 4 4 4", "SIZE 4 4 4 3"),
                   "SIZE of field 'intensity' is '3', expected 1, 2, 4 or 8");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "TYPE F F F F", "TYPE F F F Q"),
                   "TYPE of field 'intensity' is 'Q', expected I, U or F");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "SIZE 4 4 4 4", "SIZE 4 4 4 2"),
                   "field 'intensity' has TYPE F with SIZE 2");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "COUNT 1 1 1 1", "COUNT 1 1 1 0"),
                   "COUNT of field 'intensity' is '0', expected a positive integer");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "FIELDS x y z intensity", "FIELDS x y z x"), "field 'x' appears twice");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "FIELDS x y z intensity", "FIELDS x y w intensity"), "PCD has no 'z' field");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "WIDTH 2", "WIDTH -2"), "WIDTH is '-2', expected a non-negative integer");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0 1"), "VIEWPOINT needs 7 numbers");
  EXPECT_PCD_ERROR(replaced(kGoodAscii, "HEIGHT 1", "HEIGHT 1\nHEIGHT 1"), "PCD header has two HEIGHT lines");
  EXPECT_PCD_ERROR("ply\nformat ascii 1.0\n", "unknown PCD header line 'ply'");
}

TEST(PcdCorrupt, ErrorContextIsTheFilePath) {
  TempDir dir;
  const std::string path = dir.file("bad.pcd");
  sylva::testing::spit(path, replaced(kGoodAscii, "POINTS 2", "POINTS 5"));
  try {
    read_pcd(path);
    FAIL() << "no error";
  } catch (const sylva::Error& e) {
    EXPECT_EQ(e.context(), path);
    EXPECT_NE(e.message().find(path), std::string::npos);
  }
  EXPECT_THROW(read_pcd(dir.file("missing.pcd")), sylva::Error);
}

// ---- writer -----------------------------------------------------------------

sylva::PointCloud full_cloud() {
  sylva::PointCloud c;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  c.xyz = {{0.1, -2.7, 3.14159265358979}, {nan, nan, nan}, {1e6 + 0.3, -1e-7, 42.0}};
  c.intensity = {0.5f, 0.0f, 1234.5678f};
  c.time = {0.0f, 0.0123456789f, 0.1f};
  c.ring = {0, 63, 65535};
  c.label = {7, 0, 40000};
  c.extras.push_back({"range", {1.0 / 3.0, 1e300, -0.0}});
  c.extras.push_back({"normal_0", {0.1, 0.2, 0.3}});
  c.stamp = 1700000000.123456789;
  return c;
}

// `wide`: xyz written as F8 (a coordinate past 1e5 m), else F4.
void expect_same_as_written(const sylva::PointCloud& in, const sylva::PointCloud& out, bool wide) {
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const double want = wide ? in.xyz[i][a] : static_cast<float>(in.xyz[i][a]);
      if (std::isnan(want))
        EXPECT_TRUE(std::isnan(out.xyz[i][a]));
      else
        EXPECT_EQ(out.xyz[i][a], want) << "point " << i << " axis " << a;
    }
  EXPECT_EQ(out.intensity, in.intensity);
  EXPECT_EQ(out.time, in.time);
  EXPECT_EQ(out.ring, in.ring);
  EXPECT_EQ(out.label, in.label);
  EXPECT_EQ(out.stamp, in.stamp);
  ASSERT_EQ(out.extras.size(), in.extras.size());
  for (std::size_t e = 0; e < in.extras.size(); ++e) {
    EXPECT_EQ(out.extras[e].name, in.extras[e].name);
    EXPECT_EQ(out.extras[e].values, in.extras[e].values);
  }
  EXPECT_TRUE(std::signbit(out.extras[0].values[2]));  // -0.0 survives
}

TEST(PcdWrite, RoundTripAsciiAndBinary) {
  TempDir dir;
  sylva::PointCloud small = full_cloud();
  small.xyz[2] = {1e4 + 0.3, -1e-7, 42.0};
  for (const bool wide : {true, false}) {
    const sylva::PointCloud in = wide ? full_cloud() : small;
    for (const auto kind : {PcdData::Ascii, PcdData::Binary}) {
      const bool ascii = kind == PcdData::Ascii;
      SCOPED_TRACE(std::string(ascii ? "ascii" : "binary") + (wide ? " F8" : " F4"));
      const std::string path = dir.file(ascii ? "a.pcd" : "b.pcd");
      sylva::io::write_pcd(path, in, kind);
      const auto f = read_pcd(path);
      EXPECT_EQ(f.format, ascii ? "PCD 0.7 ascii" : "PCD 0.7 binary");
      const std::string xyz = wide ? "x F8, y F8, z F8" : "x F4, y F4, z F4";
      EXPECT_EQ(header_value(f, "fields"), xyz + ", intensity F4, time F4, ring U2, label U2, range F8, normal_0 F8");
      EXPECT_EQ(header_value(f, "stamp"), "1700000000.1234567");
      expect_same_as_written(in, f.cloud, wide);
    }
  }
}

TEST(PcdWrite, RoundTripMinimalAndEmpty) {
  TempDir dir;
  sylva::PointCloud xyz_only;
  xyz_only.xyz = {{1, 2, 3}};
  sylva::io::write_pcd(dir.file("one.pcd"), xyz_only, PcdData::Ascii);
  const std::string text = sylva::testing::slurp(dir.file("one.pcd"));
  EXPECT_EQ(text.find("# sylva stamp"), std::string::npos);  // stamp 0: no comment
  EXPECT_NE(text.find("FIELDS x y z\n"), std::string::npos);
  EXPECT_NE(text.find("DATA ascii\n1 2 3\n"), std::string::npos);
  const auto one = read_pcd(dir.file("one.pcd")).cloud;
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one.xyz[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(one.has_time() || one.has_intensity() || one.has_ring() || one.has_label() || !one.extras.empty());

  for (const auto kind : {PcdData::Ascii, PcdData::Binary}) {
    sylva::PointCloud empty;
    empty.stamp = 5.5;
    sylva::io::write_pcd(dir.file("empty.pcd"), empty, kind);
    const auto back = read_pcd(dir.file("empty.pcd")).cloud;
    EXPECT_EQ(back.size(), 0u);
    EXPECT_EQ(back.stamp, 5.5);
  }
}

TEST(PcdWrite, NonexistentDirectoryThrows) {
  TempDir dir;
  EXPECT_THROW(sylva::io::write_pcd(dir.file("no/such/dir/out.pcd"), full_cloud()), sylva::Error);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "no"));
}

TEST(PcdWrite, LeavesNoTempFileAndKeepsOldFileOnError) {
  TempDir dir;
  const std::string path = dir.file("out.pcd");
  sylva::io::write_pcd(path, full_cloud(), PcdData::Binary);
  auto entries = [&] {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir.path())) names.push_back(e.path().filename());
    return names;
  };
  EXPECT_EQ(entries(), std::vector<std::string>{"out.pcd"});
  const std::string before = sylva::testing::slurp(path);

  sylva::PointCloud bad = full_cloud();
  bad.intensity.pop_back();  // inconsistent field lengths
  EXPECT_THROW(sylva::io::write_pcd(path, bad), sylva::Error);
  sylva::PointCloud reserved = full_cloud();
  reserved.extras.push_back({"ring", {1, 2, 3}});  // would read back as the ring field
  EXPECT_THROW(sylva::io::write_pcd(path, reserved), sylva::Error);
  sylva::PointCloud spaced = full_cloud();
  spaced.extras.push_back({"two words", {1, 2, 3}});
  EXPECT_THROW(sylva::io::write_pcd(path, spaced), sylva::Error);

  EXPECT_EQ(entries(), std::vector<std::string>{"out.pcd"});
  EXPECT_EQ(sylva::testing::slurp(path), before);
}

}  // namespace

// No PCD file is among the shared recordings: the real RELLIS-3D scan, written as PCD,
// stands in for one (values must survive, corrupted copies must be errors).
TEST(PcdReal, RellisScanAsPcdAndCorruptedCopies) {
  SYLVA_REQUIRE_DATA("rellis3d/frame000104-1581624663_170.ply");
  const sylva::PointCloud ply =
      sylva::io::read_ply(sylva::testing::data("rellis3d/frame000104-1581624663_170.ply").string()).cloud;
  TempDir dir;
  for (const auto kind : {PcdData::Ascii, PcdData::Binary}) {
    const std::string path = dir.file(kind == PcdData::Ascii ? "a.pcd" : "b.pcd");
    sylva::io::write_pcd(path, ply, kind);
    const sylva::PointCloud pcd = read_pcd(path).cloud;
    ASSERT_EQ(pcd.size(), 131072u);
    for (std::size_t i = 0; i < ply.size(); i += 997) {
      EXPECT_EQ(pcd.xyz[i], ply.xyz[i]);
      EXPECT_EQ(pcd.time[i], ply.time[i]);
      EXPECT_EQ(pcd.ring[i], ply.ring[i]);
      EXPECT_EQ(pcd.extra("range")->values[i], ply.extra("range")->values[i]);
    }
    const std::string bytes = sylva::testing::slurp(path);
    const std::string cut = sylva::testing::truncated_copy(path, bytes.size() - 100, dir, "cut.pcd");
    EXPECT_THROW(read_pcd(cut), sylva::Error);
    const std::string head = sylva::testing::truncated_copy(path, 60, dir, "head.pcd");
    EXPECT_THROW(read_pcd(head), sylva::Error);
  }
}
