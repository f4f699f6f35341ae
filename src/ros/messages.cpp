// One field walk per message type, run by a reading or a writing archive
// (CdrIn / CdrOut): the layout is written down once for both directions.
#include "sylva/ros/messages.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "sylva/core/error.hpp"
#include "sylva/ros/cdr.hpp"

namespace sylva::ros {

std::int64_t to_nanoseconds(const Time& t) { return std::int64_t(t.sec) * 1000000000LL + t.nanosec; }

Time from_nanoseconds(std::int64_t ns) {
  std::int64_t sec = ns / 1000000000LL, rem = ns % 1000000000LL;
  if (rem < 0) {
    rem += 1000000000LL;
    sec -= 1;
  }
  return {std::int32_t(sec), std::uint32_t(rem)};
}

double ns_to_seconds(std::int64_t ns) {
  // Integers below 2^53 are exact doubles and the division is correctly rounded:
  // the result is the double nearest the decimal sec.nanosec, as strtod gives.
  if (std::llabs(ns) < (1LL << 53)) return double(ns) / 1e9;
  return double(ns / 1000000000LL) + double(ns % 1000000000LL) * 1e-9;
}

double to_seconds(const Time& t) { return ns_to_seconds(to_nanoseconds(t)); }

Time from_seconds(double s) { return from_nanoseconds(std::llround(s * 1e9)); }

namespace {

struct CdrIn {
  CdrReader& r;
  template <class T>
  void prim(T& v) { v = r.read<T>(); }
  void boolean(bool& v) { v = r.boolean(); }
  void str(std::string& s) { s = r.string(); }
  void blob(std::string& b) {
    const std::uint32_t n = r.sequence_length(1);
    b.assign(r.bytes(n));
  }
  template <class T, class F>
  void seq(std::vector<T>& v, std::size_t min_size, F&& each) {
    v.resize(r.sequence_length(min_size));
    for (auto& e : v) each(e);
  }
};

struct CdrOut {
  CdrWriter& w;
  template <class T>
  void prim(const T& v) { w.write(v); }
  void boolean(const bool& v) { w.boolean(v); }
  void str(const std::string& s) { w.string(s); }
  void blob(const std::string& b) {
    w.sequence_length(b.size());
    w.bytes(b);
  }
  template <class T, class F>
  void seq(const std::vector<T>& v, std::size_t, F&& each) {
    w.sequence_length(v.size());
    for (const auto& e : v) each(e);
  }
};

// Field walks. `M` is the message, const for CdrOut.
template <class A, class M> void walk(A& a, M& t) requires std::is_same_v<std::remove_const_t<M>, Time> {
  a.prim(t.sec); a.prim(t.nanosec);
}
template <class A, class M> void walk_header(A& a, M& h) { walk(a, h.stamp); a.str(h.frame_id); }
template <class A, class V> void walk_vec3(A& a, V& v) { a.prim(v.x); a.prim(v.y); a.prim(v.z); }
template <class A, class Q> void walk_quat(A& a, Q& q) { a.prim(q.x); a.prim(q.y); a.prim(q.z); a.prim(q.w); }
template <class A, class P> void walk_pose(A& a, P& p) { walk_vec3(a, p.position); walk_quat(a, p.orientation); }
template <class A, class Arr> void walk_array(A& a, Arr& arr) { for (auto& x : arr) a.prim(x); }

template <class A, class M> void walk_msg(A& a, M& m, PointCloud2*) {
  walk_header(a, m.header);
  a.prim(m.height); a.prim(m.width);
  a.seq(m.fields, 13, [&](auto& f) { a.str(f.name); a.prim(f.offset); a.prim(f.datatype); a.prim(f.count); });
  a.boolean(m.is_bigendian);
  a.prim(m.point_step); a.prim(m.row_step);
  a.blob(m.data);
  a.boolean(m.is_dense);
}
template <class A, class M> void walk_msg(A& a, M& m, Imu*) {
  walk_header(a, m.header);
  walk_quat(a, m.orientation); walk_array(a, m.orientation_covariance);
  walk_vec3(a, m.angular_velocity); walk_array(a, m.angular_velocity_covariance);
  walk_vec3(a, m.linear_acceleration); walk_array(a, m.linear_acceleration_covariance);
}
template <class A, class M> void walk_msg(A& a, M& m, Image*) {
  walk_header(a, m.header);
  a.prim(m.height); a.prim(m.width); a.str(m.encoding); a.prim(m.is_bigendian); a.prim(m.step);
  a.blob(m.data);
}
template <class A, class M> void walk_msg(A& a, M& m, CompressedImage*) {
  walk_header(a, m.header); a.str(m.format); a.blob(m.data);
}
template <class A, class M> void walk_msg(A& a, M& m, CameraInfo*) {
  walk_header(a, m.header);
  a.prim(m.height); a.prim(m.width); a.str(m.distortion_model);
  a.seq(m.d, 8, [&](auto& x) { a.prim(x); });
  walk_array(a, m.k); walk_array(a, m.r); walk_array(a, m.p);
  a.prim(m.binning_x); a.prim(m.binning_y);
  a.prim(m.roi.x_offset); a.prim(m.roi.y_offset); a.prim(m.roi.height); a.prim(m.roi.width);
  a.boolean(m.roi.do_rectify);
}
template <class A, class M> void walk_msg(A& a, M& m, TFMessage*) {
  a.seq(m.transforms, 8 + 4 + 4 + 56, [&](auto& t) {
    walk_header(a, t.header); a.str(t.child_frame_id);
    walk_vec3(a, t.transform.translation); walk_quat(a, t.transform.rotation);
  });
}
template <class A, class M> void walk_msg(A& a, M& m, PoseWithCovarianceStamped*) {
  walk_header(a, m.header); walk_pose(a, m.pose); walk_array(a, m.covariance);
}
template <class A, class M> void walk_msg(A& a, M& m, Odometry*) {
  walk_header(a, m.header); a.str(m.child_frame_id);
  walk_pose(a, m.pose); walk_array(a, m.pose_covariance);
  walk_vec3(a, m.twist.linear); walk_vec3(a, m.twist.angular); walk_array(a, m.twist_covariance);
}
template <class A, class M> void walk_msg(A& a, M& m, Path*) {
  walk_header(a, m.header);
  a.seq(m.poses, 8 + 4 + 56, [&](auto& p) { walk_header(a, p.header); walk_pose(a, p.pose); });
}
template <class A, class M> void walk_msg(A& a, M& m, GridMap*) {
  walk_header(a, m.header);
  a.prim(m.resolution); a.prim(m.length_x); a.prim(m.length_y); walk_pose(a, m.pose);
  a.seq(m.layers, 4, [&](auto& s) { a.str(s); });
  a.seq(m.basic_layers, 4, [&](auto& s) { a.str(s); });
  a.seq(m.data, 12, [&](auto& arr) {
    a.seq(arr.dim, 12, [&](auto& d) { a.str(d.label); a.prim(d.size); a.prim(d.stride); });
    a.prim(arr.data_offset);
    a.seq(arr.data, 4, [&](auto& x) { a.prim(x); });
  });
  a.prim(m.outer_start_index); a.prim(m.inner_start_index);
}

}  // namespace

template <class M>
M decode(std::string_view cdr, const std::string& context) {
  CdrReader r(cdr, context.empty() ? std::string(M::type) : context + ": " + M::type);
  CdrIn in{r};
  M m;
  walk_msg(in, m, static_cast<M*>(nullptr));
  return m;
}

template <class M>
std::string encode(const M& msg) {
  CdrWriter w;
  CdrOut out{w};
  walk_msg(out, msg, static_cast<M*>(nullptr));
  return w.take();
}

Header decode_header(std::string_view cdr, const std::string& context) {
  CdrReader r(cdr, context);
  CdrIn in{r};
  Header h;
  walk_header(in, h);
  return h;
}

#define SYLVA_ROS_MESSAGE(M)                                                 \
  template M decode<M>(std::string_view, const std::string&); \
  template std::string encode<M>(const M&);
SYLVA_ROS_MESSAGE(PointCloud2)
SYLVA_ROS_MESSAGE(Imu)
SYLVA_ROS_MESSAGE(Image)
SYLVA_ROS_MESSAGE(CompressedImage)
SYLVA_ROS_MESSAGE(CameraInfo)
SYLVA_ROS_MESSAGE(TFMessage)
SYLVA_ROS_MESSAGE(PoseWithCovarianceStamped)
SYLVA_ROS_MESSAGE(Odometry)
SYLVA_ROS_MESSAGE(Path)
SYLVA_ROS_MESSAGE(GridMap)
#undef SYLVA_ROS_MESSAGE

}  // namespace sylva::ros
