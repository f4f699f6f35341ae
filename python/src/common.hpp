#pragma once
// What every binding file shares: NumPy views of library arrays (no copy), arrays that adopt a
// moved std::vector (no copy), array -> library conversions (one copy, checked), SE3 <-> 4x4.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/error.hpp"
#include "sylva/core/imu_sample.hpp"
#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"

namespace sylva::python {
namespace py = pybind11;

// The layouts the zero-copy views rely on.
static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "Vector3d must be 3 packed doubles");
static_assert(sizeof(Eigen::Vector3i) == 3 * sizeof(int), "Vector3i must be 3 packed ints");
static_assert(sizeof(ImuSample) == 7 * sizeof(double), "ImuSample must be t, acc, gyro as 7 packed doubles");

// A view of `v` whose NumPy base is `owner` (the bound object holding v): no copy, alive while
// the array is. Writable: it is the object's own data.
template <class T>
py::array_t<T> view(const std::vector<T>& v, py::handle owner) {
  if (v.empty()) return py::array_t<T>(py::ssize_t(0));
  return py::array_t<T>({py::ssize_t(v.size())}, {py::ssize_t(sizeof(T))}, v.data(), owner);
}
inline py::array_t<double> view_xyz(const std::vector<Eigen::Vector3d>& v, py::handle owner) {
  if (v.empty()) return py::array_t<double>(std::vector<py::ssize_t>{0, 3});
  return py::array_t<double>({py::ssize_t(v.size()), py::ssize_t(3)},
                             {py::ssize_t(sizeof(Eigen::Vector3d)), py::ssize_t(sizeof(double))}, v.front().data(), owner);
}
// (M, 7): t, acc xyz, gyro xyz per sample.
inline py::array_t<double> view_imu(const std::vector<ImuSample>& v, py::handle owner) {
  if (v.empty()) return py::array_t<double>(std::vector<py::ssize_t>{0, 7});
  return py::array_t<double>({py::ssize_t(v.size()), py::ssize_t(7)},
                             {py::ssize_t(sizeof(ImuSample)), py::ssize_t(sizeof(double))}, &v.front().t, owner);
}

// An array that takes over a moved vector (its base is a capsule that frees it): no copy.
template <class T>
py::array_t<T> adopt(std::vector<T>&& v, std::vector<py::ssize_t> shape = {}) {
  auto* p = new std::vector<T>(std::move(v));
  py::capsule owner(p, [](void* q) { delete static_cast<std::vector<T>*>(q); });
  if (shape.empty()) shape = {py::ssize_t(p->size())};
  if (p->empty()) return py::array_t<T>(shape);
  return py::array_t<T>(shape, p->data(), owner);
}
inline py::array_t<double> adopt_xyz(std::vector<Eigen::Vector3d>&& v) {
  auto* p = new std::vector<Eigen::Vector3d>(std::move(v));
  py::capsule owner(p, [](void* q) { delete static_cast<std::vector<Eigen::Vector3d>*>(q); });
  if (p->empty()) return py::array_t<double>(std::vector<py::ssize_t>{0, 3});
  return py::array_t<double>({py::ssize_t(p->size()), py::ssize_t(3)}, p->front().data(), owner);
}

std::string shape_of(const py::array& a);

// An N x 3 array (any real dtype, any strides) as points: one copy.
std::vector<Eigen::Vector3d> to_points(py::handle obj, const char* what = "points");
// A 1-D array of length n (n < 0: any) as T: one copy.
template <class T>
std::vector<T> to_vector(py::handle obj, const char* what, py::ssize_t n = -1) {
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) {
    PyErr_Clear();
    throw Error(std::string(what) + " must be a 1-D numeric array");
  }
  if (a.ndim() != 1 || (n >= 0 && a.shape(0) != n))
    throw Error(std::string(what) + " must be a 1-D array" + (n >= 0 ? " of " + std::to_string(n) + " values" : std::string()),
                "shape " + shape_of(a));
  return std::vector<T>(a.data(), a.data() + a.shape(0));
}
Eigen::Vector3d to_vec3(py::handle obj, const char* what);
// (M, 7) t ax ay az gx gy gz, or a dict {"t": (M,), "acc": (M, 3), "gyro": (M, 3)}, or None.
std::vector<ImuSample> to_imu(py::handle obj);

// 4 x 4 homogeneous matrices.
py::array_t<double> to_matrix(const SE3& T);
SE3 to_se3(py::handle obj, const char* what);
// (K, 4, 4)
py::array_t<double> to_matrices(const std::vector<SE3>& poses);

// A point cloud's fields beside xyz as a dict of views (base: owner): time, intensity, ring,
// label and every extra field, only those the cloud has.
py::dict fields_of(const PointCloud& c, py::handle owner);

}  // namespace sylva::python
