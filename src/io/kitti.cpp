#include "sylva/io/kitti.hpp"

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/byte_reader.hpp"
#include "sylva/io/text.hpp"

namespace sylva::io {

CloudFile read_kitti_bin_memory(std::string_view data, const std::string& source) {
  // A KITTI scan has no header: its size is its only check.
  if (data.size() % 16 != 0)
    throw Error("KITTI .bin size " + std::to_string(data.size()) +
                    " is not a multiple of 16 bytes (float32 x y z intensity): truncated or not a KITTI scan",
                source);
  const std::size_t n = data.size() / 16;
  CloudFile f;
  f.format = "KITTI bin";
  f.header = {{"points", std::to_string(n)}, {"record", "float32 x y z intensity"}};
  PointCloud& c = f.cloud;
  c.xyz.resize(n);
  c.intensity.resize(n);
  const char* p = data.data();
  for (std::size_t i = 0; i < n; ++i, p += 16) {
    const float x = ByteReader::load<float>(p, Endian::Little);
    const float y = ByteReader::load<float>(p + 4, Endian::Little);
    const float z = ByteReader::load<float>(p + 8, Endian::Little);
    c.xyz[i] = {x, y, z};
    c.intensity[i] = ByteReader::load<float>(p + 12, Endian::Little);
  }
  return f;
}

CloudFile read_kitti_bin(const std::string& path) {
  const std::string data = read_file(path);
  return read_kitti_bin_memory(data, path);
}

void write_kitti_bin(const std::string& path, const PointCloud& cloud) {
  cloud.check_consistent(path);
  std::string out;
  out.reserve(cloud.size() * 16);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    for (int k = 0; k < 3; ++k) append(out, static_cast<float>(cloud.xyz[i][k]));
    append(out, cloud.has_intensity() ? cloud.intensity[i] : 0.0f);
  }
  write_file_atomic(path, out);
}

SemanticLabels read_semantic_kitti_labels_memory(std::string_view data, const std::string& source,
                                                 std::size_t expected_points) {
  if (data.size() % 4 != 0)
    throw Error("SemanticKITTI .label size " + std::to_string(data.size()) + " is not a multiple of 4 bytes",
                source);
  const std::size_t n = data.size() / 4;
  if (expected_points != 0 && n != expected_points)
    throw Error("label file has " + std::to_string(n) + " labels but the scan has " +
                    std::to_string(expected_points) + " points",
                source);
  SemanticLabels l;
  l.label.resize(n);
  l.instance.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto v = ByteReader::load<std::uint32_t>(data.data() + 4 * i, Endian::Little);
    l.label[i] = static_cast<std::uint16_t>(v & 0xffffu);
    l.instance[i] = static_cast<std::uint16_t>(v >> 16);
  }
  return l;
}

SemanticLabels read_semantic_kitti_labels(const std::string& path, std::size_t expected_points) {
  const std::string data = read_file(path);
  return read_semantic_kitti_labels_memory(data, path, expected_points);
}

CloudFile read_semantic_kitti(const std::string& bin_path, const std::string& label_path) {
  CloudFile f = read_kitti_bin(bin_path);
  if (label_path.empty()) return f;
  SemanticLabels l = read_semantic_kitti_labels(label_path, f.cloud.size());
  if (f.cloud.empty() && !l.label.empty())
    throw Error("label file has labels for an empty scan", label_path);
  f.cloud.label = std::move(l.label);
  f.cloud.add_extra("instance").values.assign(l.instance.begin(), l.instance.end());
  f.format = "SemanticKITTI bin+label";
  f.header.push_back({"labels", label_path});
  return f;
}

SE3 KittiCalib::tr() const {
  const auto it = matrices.find("Tr");
  if (it == matrices.end()) throw Error("calib has no Tr matrix");
  return SE3::from_matrix(it->second);
}

KittiCalib parse_kitti_calib(std::string_view text, const std::string& source) {
  KittiCalib calib;
  const auto lines = split_lines(text);
  for (std::size_t li = 0; li < lines.size(); ++li) {
    const auto tok = split_whitespace(lines[li]);
    if (tok.empty()) continue;
    const std::string where = source + ":" + std::to_string(li + 1);
    std::string_view name = tok[0];
    if (name.empty() || name.back() != ':') throw Error("expected 'NAME: 12 numbers'", where);
    name.remove_suffix(1);
    if (tok.size() != 13)
      throw Error("matrix " + std::string(name) + " has " + std::to_string(tok.size() - 1) + " values, expected 12",
                  where);
    Eigen::Matrix<double, 3, 4> M;
    for (int k = 0; k < 12; ++k) M(k / 4, k % 4) = parse_double(tok[1 + k], std::string(name), where);
    calib.matrices[std::string(name)] = M;
  }
  if (calib.matrices.empty()) throw Error("calib file holds no matrices", source);
  return calib;
}

KittiCalib read_kitti_calib(const std::string& path) { return parse_kitti_calib(read_file(path), path); }

}  // namespace sylva::io
