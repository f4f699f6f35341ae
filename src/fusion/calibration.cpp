#include "sylva/fusion/calibration.hpp"

#include <sstream>

#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"

namespace sylva::fusion {
namespace {

const ConfigNode* child(const ConfigNode& n, const std::string& key) {
  for (const auto& [k, c] : n.map)
    if (k == key) return &c;
  return nullptr;
}

double number(const ConfigNode* n, const std::string& key, const std::string& path) {
  const ConfigNode* c = n ? child(*n, key) : nullptr;
  if (!c) throw Error("missing '" + key + "'", path);
  return config_detail::to_double(*c, key, path);
}

struct Transform7 {
  std::array<double, 7> T = {0, 0, 0, 0, 0, 0, 1};
  template <class V>
  void visit(V& v) { v("T", T); }
};

}  // namespace

CameraModel read_intrinsics(const std::string& path) {
  const std::string text = read_file(path);
  std::istringstream in(text);
  double v[4];
  if (in >> v[0] >> v[1] >> v[2] >> v[3]) {
    std::string rest;
    if (!(in >> rest)) {
      CameraModel c;
      c.fx = v[0], c.fy = v[1], c.cx = v[2], c.cy = v[3];
      return c;
    }
  }
  CameraModel c;
  apply_config(parse_yaml(text, path), c, path);
  return c;
}

SE3 read_transform(const std::string& path) {
  const ConfigNode root = parse_yaml_file(path);
  if (root.kind != ConfigNode::Kind::Map || root.map.empty()) throw Error("transform file must be a YAML map", path);
  if (child(root, "T")) {
    Transform7 t;
    apply_config(root, t, path);
    return SE3(Eigen::Quaterniond(t.T[6], t.T[3], t.T[4], t.T[5]), Eigen::Vector3d(t.T[0], t.T[1], t.T[2]));
  }
  const ConfigNode& n = child(root, "q") ? root : root.map.front().second;
  const ConfigNode* q = child(n, "q");
  const ConfigNode* t = child(n, "t");
  if (!q || !t) throw Error("transform needs 'q: {w, x, y, z}' and 't: {x, y, z}'", path);
  const Eigen::Quaterniond quat(number(q, "w", path), number(q, "x", path), number(q, "y", path), number(q, "z", path));
  if (quat.norm() < 1e-9) throw Error("transform quaternion is zero", path);
  return SE3(quat, Eigen::Vector3d(number(t, "x", path), number(t, "y", path), number(t, "z", path)));
}

}  // namespace sylva::fusion
