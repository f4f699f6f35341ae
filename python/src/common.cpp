#include "common.hpp"

namespace sylva::python {

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::vector<Eigen::Vector3d> to_points(py::handle obj, const char* what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) {
    PyErr_Clear();
    throw Error(std::string(what) + " must be an N x 3 numeric array");
  }
  if (a.ndim() != 2 || a.shape(1) != 3) throw Error(std::string(what) + " must be an N x 3 array", "shape " + shape_of(a));
  std::vector<Eigen::Vector3d> v(std::size_t(a.shape(0)));
  if (!v.empty()) std::memcpy(v.front().data(), a.data(), v.size() * sizeof(Eigen::Vector3d));
  return v;
}

Eigen::Vector3d to_vec3(py::handle obj, const char* what) {
  const std::vector<double> v = to_vector<double>(obj, what, 3);
  const Eigen::Vector3d p(v[0], v[1], v[2]);
  if (!p.allFinite()) throw Error(std::string(what) + " must be finite");
  return p;
}

std::vector<ImuSample> to_imu(py::handle obj) {
  std::vector<ImuSample> out;
  if (obj.is_none()) return out;
  if (py::isinstance<py::dict>(obj)) {
    const py::dict d = py::reinterpret_borrow<py::dict>(obj);
    for (const char* k : {"t", "acc", "gyro"})
      if (!d.contains(k)) throw Error(std::string("imu dict needs the keys t, acc, gyro; missing '") + k + "'");
    const std::vector<double> t = to_vector<double>(d["t"], "imu['t']");
    const std::vector<Eigen::Vector3d> acc = to_points(d["acc"], "imu['acc']"), gyro = to_points(d["gyro"], "imu['gyro']");
    if (acc.size() != t.size() || gyro.size() != t.size()) throw Error("imu['t'], ['acc'] and ['gyro'] must have the same length");
    out.resize(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) out[i] = ImuSample{t[i], acc[i], gyro[i]};
    return out;
  }
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) {
    PyErr_Clear();
    throw Error("imu must be an M x 7 array (t, ax, ay, az, gx, gy, gz), a dict {t, acc, gyro} or None");
  }
  if (a.ndim() != 2 || a.shape(1) != 7)
    throw Error("imu must be an M x 7 array (t, ax, ay, az, gx, gy, gz)", "shape " + shape_of(a));
  out.resize(std::size_t(a.shape(0)));
  if (!out.empty()) std::memcpy(&out.front().t, a.data(), out.size() * sizeof(ImuSample));
  return out;
}

py::array_t<double> to_matrix(const SE3& T) {
  py::array_t<double> m({4, 4});
  const Eigen::Matrix4d M = T.matrix();
  auto r = m.mutable_unchecked<2>();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r(i, j) = M(i, j);
  return m;
}

SE3 to_se3(py::handle obj, const char* what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) {
    PyErr_Clear();
    throw Error(std::string(what) + " must be a 4 x 4 (or 3 x 4) pose matrix");
  }
  if (a.ndim() != 2 || a.shape(1) != 4 || (a.shape(0) != 4 && a.shape(0) != 3))
    throw Error(std::string(what) + " must be a 4 x 4 (or 3 x 4) pose matrix", "shape " + shape_of(a));
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  auto r = a.unchecked<2>();
  for (int i = 0; i < int(a.shape(0)); ++i)
    for (int j = 0; j < 4; ++j) M(i, j) = r(i, j);
  if (!M.allFinite()) throw Error(std::string(what) + " has a non-finite entry");
  return SE3::from_matrix(M);
}

py::array_t<double> to_matrices(const std::vector<SE3>& poses) {
  py::array_t<double> m({py::ssize_t(poses.size()), py::ssize_t(4), py::ssize_t(4)});
  auto r = m.mutable_unchecked<3>();
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Eigen::Matrix4d M = poses[k].matrix();
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) r(py::ssize_t(k), i, j) = M(i, j);
  }
  return m;
}

py::dict fields_of(const PointCloud& c, py::handle owner) {
  py::dict d;
  if (c.has_time()) d["time"] = view(c.time, owner);
  if (c.has_intensity()) d["intensity"] = view(c.intensity, owner);
  if (c.has_ring()) d["ring"] = view(c.ring, owner);
  if (c.has_label()) d["label"] = view(c.label, owner);
  for (const ExtraField& e : c.extras) d[py::str(e.name)] = view(e.values, owner);
  return d;
}

}  // namespace sylva::python
