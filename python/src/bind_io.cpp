// Readers and sources (issue 25): sylva.Cloud (io::read_cloud), sylva.open -> Source, an iterator
// of Frames as the runner builds them (pipeline/runner.cpp: the scan gate, the IMU samples up to
// each scan's end, the images), and the pose helpers the stages use (deskew, pose_at).
#include <limits>
#include <mutex>

#include "bindings.hpp"
#include "objects.hpp"
#include "sylva/core/config.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/learning/labels.hpp"
#include "sylva/core/classes.hpp"
#include "sylva/odometry/deskew.hpp"
#include "sylva/odometry/deskew.hpp"
#include "sylva/pipeline/scan_gate.hpp"

namespace sylva::python {

const PointCloud* cloud_of(py::handle obj) {
  if (py::isinstance<Frame>(obj)) return &obj.cast<Frame&>().scan;
  if (py::isinstance<Cloud>(obj)) return &obj.cast<Cloud&>().cloud;
  return nullptr;
}

namespace {

template <class T>
std::vector<T> optional_vector(const py::object& o, const char* what, std::size_t n) {
  if (o.is_none()) return {};
  return to_vector<T>(o, what, py::ssize_t(n));
}

Cloud make_cloud(const py::object& points, const py::object& time, const py::object& intensity, const py::object& ring,
                 const py::object& label, double stamp, const py::object& extras) {
  Cloud c;
  c.cloud.xyz = to_points(points);
  const std::size_t n = c.cloud.size();
  c.cloud.time = optional_vector<float>(time, "time", n);
  c.cloud.intensity = optional_vector<float>(intensity, "intensity", n);
  c.cloud.ring = optional_vector<std::uint16_t>(ring, "ring", n);
  c.cloud.label = optional_vector<std::uint16_t>(label, "label", n);
  c.cloud.stamp = stamp;
  if (!extras.is_none())
    for (const auto& [k, v] : extras.cast<py::dict>()) {
      const std::string name = py::str(k);
      c.cloud.add_extra(name).values = to_vector<double>(v, name.c_str(), py::ssize_t(n));
    }
  return c;
}

py::object optional_view_time(const PointCloud& c, py::handle owner) {
  return c.has_time() ? py::object(view(c.time, owner)) : py::object(py::none());
}

py::dict source_info(const pipeline::SourceInfo& s) {
  py::dict d;
  d["path"] = s.path;
  d["kind"] = s.kind;
  d["frames"] = s.frames;
  d["period"] = s.period;
  d["T_base_lidar"] = to_matrix(s.T_base_lidar);
  d["T_base_imu"] = to_matrix(s.T_base_imu);
  d["lidar_min_range"] = s.lidar_min_range;
  d["robot_height"] = s.robot_height;
  py::list cams;
  for (const pipeline::CameraInfo& c : s.cameras) {
    py::dict cd;
    cd["name"] = c.name;
    cd["width"] = c.model.width, cd["height"] = c.model.height;
    cd["fx"] = c.model.fx, cd["fy"] = c.model.fy, cd["cx"] = c.model.cx, cd["cy"] = c.model.cy;
    cd["distortion"] = c.model.distortion;
    cd["T_camera_lidar"] = to_matrix(c.T_camera_lidar);
    cams.append(cd);
  }
  d["cameras"] = cams;
  d["notes"] = s.notes;
  d["warnings"] = s.warnings;
  return d;
}

py::dict source_truth(const pipeline::SourceTruth& t) {
  py::dict d;
  if (t.base_trajectory) {
    d["base_trajectory"] = py::dict(py::arg("stamps") = py::array_t<double>(py::ssize_t(t.base_trajectory->stamps.size()),
                                                                            t.base_trajectory->stamps.data()),
                                    py::arg("poses") = to_matrices(t.base_trajectory->poses));
  }
  if (!t.scan_end_poses.empty()) d["scan_end_poses"] = t.scan_end_poses;
  if (!t.grid_truth_dir.empty()) d["grid_truth_dir"] = t.grid_truth_dir;
  if (t.sequence) d["sequence_yaml"] = to_yaml(*t.sequence);
  return d;
}

py::array_t<std::uint8_t> image_view(const io::Image8& im, py::handle owner) {
  if (im.data.empty()) return py::array_t<std::uint8_t>(std::vector<py::ssize_t>{0, 0});
  const py::ssize_t c = im.channels;
  if (c == 1)
    return py::array_t<std::uint8_t>({py::ssize_t(im.height), py::ssize_t(im.width)}, {py::ssize_t(im.width), py::ssize_t(1)},
                                     im.data.data(), owner);
  return py::array_t<std::uint8_t>({py::ssize_t(im.height), py::ssize_t(im.width), c}, {im.width * c, c, py::ssize_t(1)},
                                   im.data.data(), owner);
}

py::list frame_images(Frame& f, py::handle owner) {
  if (!f.images) {
    py::gil_scoped_release nogil;
    f.images = f.source ? f.source->read_images(f.index) : std::vector<pipeline::CameraImage>{};
  }
  py::list out;
  for (const pipeline::CameraImage& im : *f.images) {
    py::dict d;
    d["camera"] = im.camera;
    d["stamp"] = im.stamp;
    d["rgb"] = image_view(im.images.rgb, owner);
    if (!im.images.label_image.data.empty()) d["labels"] = image_view(im.images.label_image, owner);
    if (!im.images.class_image.data.empty()) d["classes"] = image_view(im.images.class_image, owner);
    if (!im.images.confidence_image.data.empty()) d["confidence"] = image_view(im.images.confidence_image, owner);
    out.append(d);
  }
  return out;
}

// The runner's reader loop (pipeline/runner.cpp) one frame at a time.
class FrameIterator {
 public:
  FrameIterator(std::shared_ptr<pipeline::FrameSource> s, std::size_t max_frames)
      : source_(std::move(s)),
        pending_(std::make_shared<std::vector<std::string>>()),
        gate_([p = pending_](const std::string& w) { p->push_back(w); }) {
    frames_ = max_frames > 0 ? std::min(max_frames, source_->info().frames) : source_->info().frames;
  }
  Frame next() {
    while (k_ < frames_) {
      const std::size_t k = k_++;
      std::optional<PointCloud> scan;
      std::string load_error;
      {
        py::gil_scoped_release nogil;
        try {
          scan = source_->read_scan(k);
        } catch (const Error& e) {
          load_error = e.message();
        }
      }
      Frame f;
      f.source = source_;
      f.index = k;
      if (scan) f.scan_index = finite_index(*scan), f.points_in_file = scan->size();
      std::optional<PointCloud> admitted = gate_.admit(k, std::move(scan), load_error);
      flush_warnings();
      if (!admitted) continue;
      f.scan = std::move(*admitted);
      std::tie(f.t_start, f.t_end) = scan_time_span(f.scan);
      const std::vector<ImuSample>& imu = source_->imu();
      while (imu_next_ < imu.size() && imu[imu_next_].t <= f.t_end + 1e-9) f.imu.push_back(imu[imu_next_++]);
      if (const auto& gt = source_->info().truth.base_trajectory; gt && !gt->empty()) {
        f.truth_start = io::pose_at(*gt, f.t_start);
        f.truth_end = io::pose_at(*gt, f.t_end);
      }
      return f;
    }
    throw py::stop_iteration();
  }
  py::dict skipped() const { return py::module_::import("json").attr("loads")(gate_.report().dump()); }

 private:
  static std::vector<std::uint32_t> finite_index(const PointCloud& c) {
    std::vector<std::uint32_t> idx;
    for (std::size_t i = 0; i < c.size(); ++i)
      if (c.xyz[i].allFinite()) idx.push_back(std::uint32_t(i));
    if (idx.size() == c.size()) idx.clear();
    return idx;
  }
  void flush_warnings() {
    std::vector<std::string> w;
    w.swap(*pending_);
    if (w.empty()) return;
    py::object warn = py::module_::import("warnings").attr("warn");
    for (const std::string& s : w) warn(s, py::module_::import("builtins").attr("RuntimeWarning"), 1);
  }
  std::shared_ptr<pipeline::FrameSource> source_;
  std::shared_ptr<std::vector<std::string>> pending_;  // the gate's warnings (shared: the iterator moves)
  pipeline::ScanGate gate_;
  std::size_t frames_ = 0, k_ = 0, imu_next_ = 0;
};

// pipeline/odometry_stage.cpp make_cloud + map_stage.cpp world_points, step for step (so that the
// points are bit-identical to what the CLI's map and grid stages integrate).
py::tuple deskew(py::handle scan_obj, py::object poses, py::object T_end_obj, py::object t_start_obj,
                 py::object t_end_obj, py::object T_base_lidar_obj, double min_range) {
  const PointCloud* scan = cloud_of(scan_obj);
  if (!scan) throw Error("deskew needs a sylva.Frame or a sylva.Cloud (points with times and stamp)");
  const Frame* frame = py::isinstance<Frame>(scan_obj) ? &scan_obj.cast<Frame&>() : nullptr;
  auto [t_start, t_end] = scan_time_span(*scan);
  SE3 T_start, T_end;
  if (poses.is_none()) {  // the frame's truth poses (pipeline OdometryStage::trajectory with --poses gt)
    if (!frame || !frame->truth_start || !frame->truth_end)
      throw Error("deskew without poses needs a Frame of a source with the simulator's truth");
    T_start = *frame->truth_start, T_end = *frame->truth_end;
  } else if (py::isinstance<Registration>(poses)) {  // the odometry's (OdometryStage::lio)
    const odometry::FrameResult& r = poses.cast<const Registration&>().r;
    T_start = r.start_pose, T_end = r.pose, t_start = r.start_time, t_end = r.time;
  } else {
    if (T_end_obj.is_none()) throw Error("deskew(scan, T_start, T_end): T_end is missing");
    T_start = to_se3(poses, "T_start"), T_end = to_se3(T_end_obj, "T_end");
  }
  SE3 T_base_lidar;
  if (py::isinstance<Source>(T_base_lidar_obj)) T_base_lidar = T_base_lidar_obj.cast<Source&>().source->info().T_base_lidar;
  else if (!T_base_lidar_obj.is_none()) T_base_lidar = to_se3(T_base_lidar_obj, "T_base_lidar");
  else if (frame && frame->source) T_base_lidar = frame->source->info().T_base_lidar;
  if (!t_start_obj.is_none()) t_start = t_start_obj.cast<double>();
  if (!t_end_obj.is_none()) t_end = t_end_obj.cast<double>();
  std::vector<Eigen::Vector3d> world;
  std::vector<std::uint32_t> index;
  Eigen::Vector3d origin;
  {
    py::gil_scoped_release nogil;
    const PointCloud d = odometry::redeskew(transformed(*scan, T_base_lidar), T_start, t_start, T_end, t_end, min_range,
                                            std::numeric_limits<double>::infinity(), T_base_lidar.translation(), &index);
    const PointCloud cloud = transformed(d, T_base_lidar.inverse());
    const SE3 T_world_lidar = T_end * T_base_lidar;
    world.resize(cloud.size());
    for (std::size_t i = 0; i < world.size(); ++i) world[i] = T_world_lidar * cloud.xyz[i];
    origin = T_world_lidar.translation();
  }
  return py::make_tuple(adopt_xyz(std::move(world)), py::array_t<double>(3, origin.data()), adopt(std::move(index)));
}

}  // namespace

void bind_io(py::module_& m) {
  py::class_<Cloud>(m, "Cloud",
                    "A point cloud (core/point_cloud.hpp): points (N x 3 float64, the library's own array) and "
                    "per-point fields; every array is a view into this object (no copy).")
      .def(py::init(&make_cloud), py::arg("points"), py::arg("time") = py::none(), py::arg("intensity") = py::none(),
           py::arg("ring") = py::none(), py::arg("label") = py::none(), py::arg("stamp") = 0.0, py::arg("extras") = py::none(),
           "A cloud from arrays (copied into the library's layout).")
      .def_property_readonly("points", [](py::object self) { return view_xyz(self.cast<Cloud&>().cloud.xyz, self); },
                             "N x 3 float64 view (metres).")
      .def_property_readonly("fields", [](py::object self) { return fields_of(self.cast<Cloud&>().cloud, self); },
                             "Dict of per-point views: time (float32, s after stamp), intensity (float32), ring "
                             "(uint16), label (uint16), extra fields (float64); only those present.")
      .def_property_readonly("times", [](py::object self) { return optional_view_time(self.cast<Cloud&>().cloud, self); },
                             "Per-point time (float32, s after stamp) or None.")
      .def_property("stamp", [](const Cloud& c) { return c.cloud.stamp; }, [](Cloud& c, double s) { c.cloud.stamp = s; })
      .def_property_readonly("format", [](const Cloud& c) { return c.format; })
      .def("__len__", [](const Cloud& c) { return c.cloud.size(); })
      .def("write", [](const Cloud& c, const std::string& path) {
             py::gil_scoped_release nogil;
             io::write_cloud(path, c.cloud);
           }, py::arg("path"), "Writes .ply / .pcd / .bin by extension (atomic).")
      .def("__repr__", [](const Cloud& c) {
        std::string f;
        for (const std::string& n : c.cloud.field_names()) f += (f.empty() ? "" : " ") + n;
        return "<sylva.Cloud " + std::to_string(c.cloud.size()) + " points: " + f + ">";
      });

  m.def(
      "read_cloud",
      [](const std::string& path) {
        Cloud c;
        {
          py::gil_scoped_release nogil;
          io::CloudFile f = io::read_cloud(path);
          c.cloud = std::move(f.cloud);
          c.format = std::move(f.format);
        }
        return c;
      },
      py::arg("path"), "Reads a PLY, PCD, LAS or KITTI .bin into a Cloud (io::read_cloud).");

  py::class_<Frame>(m, "Frame",
                    "One scan as the runner gives it to the stages: finite points only (sensor frame), the IMU "
                    "samples since the previous frame, the camera images, the truth poses where the source has them.")
      .def_readonly("index", &Frame::index, "Scan index in the source.")
      .def_property_readonly("points", [](py::object self) { return view_xyz(self.cast<Frame&>().scan.xyz, self); },
                             "N x 3 float64 view, LiDAR frame.")
      .def_property_readonly("times", [](py::object self) { return optional_view_time(self.cast<Frame&>().scan, self); },
                             "Per-point time (float32, s after stamp) or None.")
      .def_property_readonly("stamp", [](const Frame& f) { return f.scan.stamp; })
      .def_property_readonly("fields", [](py::object self) { return fields_of(self.cast<Frame&>().scan, self); })
      .def_property_readonly("imu", [](py::object self) { return view_imu(self.cast<Frame&>().imu, self); },
                             "M x 7 float64 view: t, acc xyz (m/s^2), gyro xyz (rad/s), IMU frame.")
      .def_property_readonly("images", [](py::object self) { return frame_images(self.cast<Frame&>(), self); },
                             "List of dicts {camera, stamp, rgb (H x W x 3 uint8), labels/classes/confidence where "
                             "present}; read on first access.")
      .def_readonly("t_start", &Frame::t_start, "First point time (absolute s).")
      .def_readonly("t_end", &Frame::t_end, "Last point time (absolute s).")
      .def_property_readonly("truth_pose",
                             [](const Frame& f) { return f.truth_end ? py::object(to_matrix(*f.truth_end)) : py::object(py::none()); },
                             "The simulator's base pose at t_end (4 x 4) or None.")
      .def_property_readonly("truth_start_pose",
                             [](const Frame& f) { return f.truth_start ? py::object(to_matrix(*f.truth_start)) : py::object(py::none()); },
                             "The simulator's base pose at t_start (4 x 4) or None.")
      .def_property_readonly("scan_index",
                             [](py::object self) {
                               const Frame& f = self.cast<Frame&>();
                               return f.scan_index.empty() ? py::object(py::none()) : py::object(view(f.scan_index, self));
                             },
                             "Index in the file of each point (None: the file had no non-finite points).")
      .def_readonly("points_in_file", &Frame::points_in_file)
      .def("cloud", [](const Frame& f) { return Cloud{f.scan, ""}; }, "The scan as a Cloud (a copy).")
      .def("__len__", [](const Frame& f) { return f.scan.size(); })
      .def("__repr__", [](const Frame& f) {
        return "<sylva.Frame " + std::to_string(f.index) + ": " + std::to_string(f.scan.size()) + " points, " +
               std::to_string(f.imu.size()) + " IMU samples>";
      });

  py::class_<FrameIterator>(m, "FrameIterator")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &FrameIterator::next)
      .def_property_readonly("skipped", &FrameIterator::skipped, "The scan gate's report: skipped scans by reason.");

  py::class_<Source, std::shared_ptr<Source>>(m, "Source",
                                              "A recording (pipeline/frame_source.hpp): sylva or KITTI sequence, ROS 2 "
                                              "bag, Ouster pcap or one scan file. Iterate it for Frames.")
      .def_property_readonly("info", [](const Source& s) { return source_info(s.source->info()); },
                             "kind, frames, period, T_base_lidar, T_base_imu, lidar_min_range, robot_height, cameras, "
                             "notes, warnings.")
      .def_property_readonly("truth", [](const Source& s) { return source_truth(s.source->info().truth); },
                             "What the simulator knows: base_trajectory {stamps, poses}, scan_end_poses, grid_truth_dir, "
                             "sequence_yaml (only those present).")
      .def_property_readonly("imu", [](py::object self) { return view_imu(self.cast<Source&>().source->imu(), self); },
                             "Every IMU sample, M x 7 float64 view (t, acc, gyro).")
      .def_property_readonly("T_base_lidar", [](const Source& s) { return to_matrix(s.source->info().T_base_lidar); })
      .def_property_readonly("T_base_imu", [](const Source& s) { return to_matrix(s.source->info().T_base_imu); })
      .def("__len__", [](const Source& s) { return s.source->info().frames; })
      .def("__iter__", [](const Source& s) { return FrameIterator(s.source, 0); })
      .def("frames", [](const Source& s, std::size_t max_frames) { return FrameIterator(s.source, max_frames); },
           py::arg("max_frames") = 0, "An iterator over the first max_frames frames (0: all).")
      .def(
          "read_scan",
          [](const Source& s, std::size_t k) {
            if (k >= s.source->info().frames) throw py::index_error("scan index out of range");
            Cloud c;
            py::gil_scoped_release nogil;
            c.cloud = s.source->read_scan(k);
            return c;
          },
          py::arg("k"), "Scan k as read (sensor frame, no gate): a Cloud.")
      .def("__repr__", [](const Source& s) {
        return "<sylva.Source " + s.source->info().kind + " '" + s.path + "': " + std::to_string(s.source->info().frames) +
               " scans>";
      });

  m.def(
      "open",
      [](const std::string& path, const std::string& lidar_topic, const std::string& imu_topic, const std::string& meta,
         py::object T_base_lidar) {
        pipeline::SourceOptions o;
        o.lidar_topic = lidar_topic, o.imu_topic = imu_topic, o.ouster_metadata = meta;
        if (py::isinstance<py::str>(T_base_lidar)) o.T_base_lidar = pipeline::parse_pose(T_base_lidar.cast<std::string>());
        else if (!T_base_lidar.is_none()) o.T_base_lidar = to_se3(T_base_lidar, "T_base_lidar");
        auto s = std::make_shared<Source>();
        s->path = path;
        py::gil_scoped_release nogil;
        s->source = pipeline::open_source(path, o);
        return s;
      },
      py::arg("path"), py::kw_only(), py::arg("lidar_topic") = "", py::arg("imu_topic") = "", py::arg("meta") = "",
      py::arg("T_base_lidar") = py::none(), "Opens any input the runner reads (pipeline::open_source).");

  m.def("deskew", &deskew, py::arg("scan"), py::arg("poses") = py::none(), py::arg("T_end") = py::none(), py::kw_only(),
        py::arg("t_start") = py::none(), py::arg("t_end") = py::none(), py::arg("T_base_lidar") = py::none(),
        py::arg("min_range") = 0.0,
        "The scan (Frame or Cloud) re-deskewed between two base poses, points closer than min_range to the sensor "
        "dropped, in the world frame, as the CLI's map and grid stages take it (D4.4 §3). poses: a Registration "
        "(the odometry's poses and times, exact), or T_start with T_end (4 x 4, at the scan's first and last point "
        "time unless t_start / t_end say), or None (the frame's truth poses). T_base_lidar: 4 x 4 or a Source "
        "(default: the frame's source). Returns (world N x 3, sensor origin (3,), index into the scan (uint32)).");
  m.def(
      "pose_at",
      [](py::handle stamps, py::handle poses, double t) {
        const std::vector<double> s = to_vector<double>(stamps, "stamps");
        auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(poses);
        if (!a || a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4 || std::size_t(a.shape(0)) != s.size()) {
          PyErr_Clear();
          throw Error("poses must be a K x 4 x 4 array, one per stamp");
        }
        std::vector<SE3> p;
        for (py::ssize_t k = 0; k < a.shape(0); ++k) p.push_back(to_se3(a[py::int_(k)], "poses[k]"));
        io::Trajectory traj;
        traj.stamps = s, traj.poses = std::move(p);
        return to_matrix(io::pose_at(traj, t));
      },
      py::arg("stamps"), py::arg("poses"), py::arg("t"), "Pose at t by se(3) interpolation (held at the ends).");
  m.def(
      "label_scores",
      [](py::handle labels) {
        const std::vector<std::uint16_t> l = to_vector<std::uint16_t>(labels, "labels");
        std::vector<float> s(l.size(), std::numeric_limits<float>::quiet_NaN());
        for (std::size_t i = 0; i < l.size(); ++i)
          if (const auto t = traversability_target(l[i])) s[i] = *t;
        return adopt(std::move(s));
      },
      py::arg("labels"), "Traversability targets of sylva classes (NaN: no score), what `--scores labels` fuses.");
}

}  // namespace sylva::python
