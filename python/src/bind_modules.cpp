// The modules (issue 25): Odometry (odometry/odometry.hpp), Classifier (learning/classifier.hpp),
// VdbMap (map/vdb_map.hpp), SemanticGrid (grid/semantic_grid.hpp). Each long call releases the
// GIL; each object has a mutex, so two Python threads may share one (they take turns) and two
// objects run in parallel.
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>

#include "bindings.hpp"
#include "objects.hpp"
#include "sylva/grid/semantic_grid.hpp"
#include "sylva/learning/classifier.hpp"
#include "sylva/map/traversability.hpp"
#include "sylva/map/vdb_map.hpp"
#include "sylva/odometry/odometry.hpp"
#include "sylva/pipeline/system.hpp"
#include "sylva/pipeline/system_config.hpp"

namespace sylva::python {
namespace {

// A config argument: the section object, the whole Config (its section), a dict, or None.
template <class T>
T section_of(py::handle obj, T pipeline::SystemConfig::*member) {
  if (obj.is_none()) return T{};
  if (py::isinstance<T>(obj)) return obj.cast<T>();
  if (py::isinstance<pipeline::SystemConfig>(obj)) return obj.cast<const pipeline::SystemConfig&>().*member;
  if (py::isinstance<py::dict>(obj)) {
    py::object t = py::module_::import("sylva._sylva").attr(py::type::of<T>().attr("__name__"))();
    t.attr("update")(obj);
    return t.cast<T>();
  }
  throw Error(std::string("config must be a ") + py::str(py::type::of<T>().attr("__name__")).cast<std::string>() +
              ", a sylva.Config, a dict or None");
}

// ---------------------------------------------------------------------------------------------
// Odometry

py::dict diagnostics(const odometry::FrameResult& r) {
  py::dict d;
  d["iterations"] = r.iterations;
  d["correspondences"] = r.correspondences;
  d["keypoints"] = r.keypoints.size();
  d["threshold"] = r.threshold;
  d["beta"] = r.beta;
  d["imu_used"] = r.imu_used;
  d["gravity_term"] = r.gravity_term;
  d["imu_gap"] = r.imu_gap;
  d["first_frame"] = r.first_frame;
  // Issue 24: as frames.csv's degenerate, translation_ratio, rotation_ratio, weak_x/y/z.
  const odometry::Degeneracy& g = r.degeneracy;
  d["degenerate"] = g.degenerate;
  d["translation_ratio"] = g.translation_ratio();
  d["rotation_ratio"] = g.rotation_ratio();
  d["weak_translation"] = py::make_tuple(g.weak_translation.x(), g.weak_translation.y(), g.weak_translation.z());
  return d;
}

// 6 x 6 pose covariance over (x, y, z, rx, ry, rz), as nav_msgs/Odometry.
py::array_t<double> covariance_of(const odometry::Degeneracy& g) {
  py::array_t<double> m({6, 6});
  auto a = m.mutable_unchecked<2>();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) a(i, j) = g.covariance(i, j);
  return m;
}

class Odometry {
 public:
  Odometry(const odometry::OdometryConfig& c, const SE3& T_base_lidar, const SE3& T_base_imu)
      : lio_(c, T_base_lidar, T_base_imu), T_base_lidar_(T_base_lidar), T_base_imu_(T_base_imu) {}
  Registration register_scan(const PointCloud& scan, const std::vector<ImuSample>& imu) {
    py::gil_scoped_release nogil;
    std::lock_guard lock(mutex_);
    return Registration{lio_.register_frame(scan, lio_.config().use_imu ? imu : std::vector<ImuSample>{})};
  }
  const odometry::LidarInertialOdometry& lio() const { return lio_; }
  const SE3& T_base_lidar() const { return T_base_lidar_; }
  const SE3& T_base_imu() const { return T_base_imu_; }
  std::mutex& mutex() const { return mutex_; }

 private:
  odometry::LidarInertialOdometry lio_;
  SE3 T_base_lidar_, T_base_imu_;
  mutable std::mutex mutex_;
};

std::unique_ptr<Odometry> make_odometry(py::handle config, py::handle source, py::handle T_base_lidar, py::handle T_base_imu,
                                        std::optional<bool> use_imu) {
  odometry::OdometryConfig c = section_of(config, &pipeline::SystemConfig::odometry);
  if (use_imu) c.use_imu = *use_imu;
  SE3 Tbl, Tbi;
  if (!source.is_none()) {
    if (!py::isinstance<Source>(source)) throw Error("source must be a sylva.Source (sylva.open)");
    const Source& s = source.cast<const Source&>();
    Tbl = s.source->info().T_base_lidar, Tbi = s.source->info().T_base_imu;
    if (s.source->imu().empty()) c.use_imu = false;  // as the CLI does for a recording without IMU
  }
  if (!T_base_lidar.is_none()) Tbl = to_se3(T_base_lidar, "T_base_lidar");
  if (!T_base_imu.is_none()) Tbi = to_se3(T_base_imu, "T_base_imu");
  pipeline::SystemConfig sc;
  sc.odometry = c;
  pipeline::validate(sc);
  return std::make_unique<Odometry>(c, Tbl, Tbi);
}

void bind_odometry(py::module_& m) {
  py::class_<Registration>(m, "Registration",
                           "One register() result (odometry::FrameResult): base poses and the diagnostics that "
                           "frames.csv and report.json carry. np.asarray(result) is the 4 x 4 pose.")
      .def_property_readonly("pose", [](const Registration& r) { return to_matrix(r.r.pose); }, "Base pose at scan end, 4 x 4.")
      .def_property_readonly("start_pose", [](const Registration& r) { return to_matrix(r.r.start_pose); },
                             "Base pose at the first point time (motion model), 4 x 4.")
      .def_property_readonly("time", [](const Registration& r) { return r.r.time; }, "Scan end (absolute s).")
      .def_property_readonly("start_time", [](const Registration& r) { return r.r.start_time; }, "First point time (absolute s).")
      .def_property_readonly("keypoints", [](const Registration& r) {
        std::vector<Eigen::Vector3d> k = r.r.keypoints;
        return adopt_xyz(std::move(k));
      }, "Registration keypoints (base frame), K x 3 (a copy).")
      .def_property_readonly("iterations", [](const Registration& r) { return r.r.iterations; })
      .def_property_readonly("correspondences", [](const Registration& r) { return r.r.correspondences; })
      .def_property_readonly("threshold", [](const Registration& r) { return r.r.threshold; },
                             "Adaptive correspondence threshold used (m).")
      .def_property_readonly("beta", [](const Registration& r) { return r.r.beta; }, "Gravity term weight (D4.4 eq. 15).")
      .def_property_readonly("imu_used", [](const Registration& r) { return r.r.imu_used; })
      .def_property_readonly("gravity_term", [](const Registration& r) { return r.r.gravity_term; })
      .def_property_readonly("imu_gap", [](const Registration& r) { return r.r.imu_gap; })
      .def_property_readonly("first_frame", [](const Registration& r) { return r.r.first_frame; })
      .def_property_readonly("degenerate", [](const Registration& r) { return r.r.degeneracy.degenerate; },
                             "The scene left a translation direction unconstrained (issue 24; frames.csv degenerate).")
      .def_property_readonly("covariance", [](const Registration& r) { return covariance_of(r.r.degeneracy); },
                             "6 x 6 pose covariance (x, y, z, rx, ry, rz; m^2, rad^2), zero on the first frame.")
      .def_property_readonly("diagnostics", [](const Registration& r) { return diagnostics(r.r); },
                             "Dict of the diagnostics (iterations, correspondences, keypoints, threshold, beta, imu_used, "
                             "gravity_term, imu_gap, first_frame, degenerate, translation_ratio, rotation_ratio, "
                             "weak_translation).")
      .def("__array__", [](const Registration& r, py::object dtype, py::object) {
        py::array a = to_matrix(r.r.pose);
        return dtype.is_none() ? a : py::array(a.attr("astype")(dtype));
      }, py::arg("dtype") = py::none(), py::arg("copy") = py::none())
      .def("__repr__", [](const Registration& r) {
        const Eigen::Vector3d t = r.r.pose.translation();
        return "<sylva.Registration t=(" + std::to_string(t.x()) + ", " + std::to_string(t.y()) + ", " +
               std::to_string(t.z()) + ") iterations=" + std::to_string(r.r.iterations) + ">";
      });

  py::class_<Odometry>(m, "Odometry",
                       "The LiDAR-inertial odometry (odometry::LidarInertialOdometry, D4.4 §2). Extrinsics from "
                       "source= (a sylva.Source) or T_base_lidar / T_base_imu (4 x 4; default identity).")
      .def(py::init(&make_odometry), py::arg("config") = py::none(), py::kw_only(), py::arg("source") = py::none(),
           py::arg("T_base_lidar") = py::none(), py::arg("T_base_imu") = py::none(), py::arg("use_imu") = py::none())
      .def(
          "register",
          [](Odometry& o, py::object points, py::object times, py::object imu, double stamp) {
            if (const PointCloud* c = cloud_of(points)) {  // a Frame (its IMU unless imu= is given) or a Cloud
              if (!times.is_none()) throw Error("register(frame) takes the frame's own times");
              std::vector<ImuSample> samples;
              if (!imu.is_none()) samples = to_imu(imu);
              else if (py::isinstance<Frame>(points)) samples = points.cast<Frame&>().imu;
              return o.register_scan(*c, samples);
            }
            PointCloud scan;
            scan.xyz = to_points(points);
            if (!times.is_none()) scan.time = to_vector<float>(times, "times", py::ssize_t(scan.size()));
            scan.stamp = stamp;
            return o.register_scan(scan, to_imu(imu));
          },
          py::arg("points"), py::arg("times") = py::none(), py::arg("imu") = py::none(), py::arg("stamp") = 0.0,
          "Registers one scan: points N x 3 (LiDAR frame) or a sylva.Frame / sylva.Cloud; times per point (s after "
          "stamp); imu the samples since the previous call (M x 7: t, acc, gyro, or a dict {t, acc, gyro}). Returns a "
          "Registration (np.asarray(r) is the 4 x 4 base pose at scan end). Arrays are used as given; the runner's "
          "scan gate (non-finite points dropped, scans under 100 points skipped) is what sylva.open's Frames went "
          "through. Releases the GIL.")
      .def_property_readonly("poses", [](const Odometry& o) {
        std::lock_guard lock(o.mutex());
        return to_matrices(o.lio().poses());
      }, "K x 4 x 4 base poses at each scan end so far.")
      .def_property_readonly("times", [](const Odometry& o) {
        std::lock_guard lock(o.mutex());
        return py::array_t<double>(py::ssize_t(o.lio().times().size()), o.lio().times().data());
      }, "Scan end times (s).")
      .def_property_readonly("config", [](const Odometry& o) { return o.lio().config(); })
      .def_property_readonly("T_base_lidar", [](const Odometry& o) { return to_matrix(o.T_base_lidar()); })
      .def_property_readonly("T_base_imu", [](const Odometry& o) { return to_matrix(o.T_base_imu()); })
      .def_property_readonly("local_map_voxels", [](const Odometry& o) {
        std::lock_guard lock(o.mutex());
        return o.lio().local_map().num_voxels();
      })
      .def_property_readonly("local_map_points", [](const Odometry& o) {
        std::lock_guard lock(o.mutex());
        return o.lio().local_map().num_points();
      })
      .def_property_readonly("gyro_bias", [](const Odometry& o) {
        const Eigen::Vector3d& b = o.lio().gyro_bias();
        return py::array_t<double>(3, b.data());
      });
}

// ---------------------------------------------------------------------------------------------
// Classifier

struct PyClassifier {
  learning::Classifier net;
  std::string path;
  mutable std::mutex mutex;
  explicit PyClassifier(learning::Classifier n, std::string p) : net(std::move(n)), path(std::move(p)) {}
};

void bind_classifier(py::module_& m) {
  py::class_<PyClassifier>(m, "Classifier", "The traversability network (learning::Classifier, D4.4 §3).")
      .def_static(
          "load",
          [](const std::string& path) {
            py::gil_scoped_release nogil;
            learning::configure_threads();  // as the CLI: single-threaded torch, TBB kernels own the cores
            return std::make_unique<PyClassifier>(learning::Classifier::load(path), path);
          },
          py::arg("path"), "Loads a trained model (models/traversability.pt).")
      .def(
          "classify",
          [](const PyClassifier& c, py::object points, py::object T_base_lidar_obj) {
            PointCloud own;
            const PointCloud* scan = cloud_of(points);
            if (!scan) own.xyz = to_points(points), scan = &own;
            SE3 T_base_lidar;  // as ClassificationStage: the source's extrinsic
            if (!T_base_lidar_obj.is_none()) T_base_lidar = to_se3(T_base_lidar_obj, "T_base_lidar");
            else if (py::isinstance<Frame>(points) && points.cast<Frame&>().source)
              T_base_lidar = points.cast<Frame&>().source->info().T_base_lidar;
            learning::Classification r;
            {
              py::gil_scoped_release nogil;
              std::lock_guard lock(c.mutex);
              r = c.net.classify(*scan, T_base_lidar);
            }
            return py::make_tuple(adopt(std::move(r.score)), adopt(std::move(r.label)));
          },
          py::arg("points"), py::arg("T_base_lidar") = py::none(),
          "Per-point traversability score (float32, NaN outside the range gate) and 4-class label (uint8: 0 ground, "
          "1 shrub, 2 stem, 3 canopy, 255 ignored) of N x 3 points (sensor frame) or a Frame / Cloud. T_base_lidar "
          "(4 x 4; default a Frame's source extrinsic, else identity) puts the points in the base frame the network "
          "reads. The arrays adopt the library's vectors (no copy). Releases the GIL.")
      .def_property_readonly("config", [](const PyClassifier& c) { return c.net.config(); })
      .def_property_readonly("parameters", [](const PyClassifier& c) { return c.net.parameter_count(); })
      .def_readonly("path", &PyClassifier::path)
      .def("summary", [](const PyClassifier& c) { return c.net.summary(); });
  m.def("default_model_path", &pipeline::default_model_path, "models/traversability.pt as the CLI finds it.");
}

// ---------------------------------------------------------------------------------------------
// VdbMap

struct PyMap {
  map::VdbMap map;
  mutable std::mutex mutex;
  explicit PyMap(map::VdbMap m) : map(std::move(m)) {}
};

py::dict voxel_arrays(std::vector<Eigen::Vector3i>&& keys, std::vector<Eigen::Vector3d>&& centers, std::vector<float>&& p_occ,
                      std::vector<float>&& p_trav, std::vector<std::uint8_t>&& state) {
  py::dict d;
  const py::ssize_t n = py::ssize_t(keys.size());
  std::vector<int> k(keys.size() * 3);
  if (!keys.empty()) std::memcpy(k.data(), keys.front().data(), k.size() * sizeof(int));
  d["keys"] = adopt(std::move(k), {n, 3});
  d["centers"] = adopt_xyz(std::move(centers));
  d["p_occupancy"] = adopt(std::move(p_occ));
  d["p_traversability"] = adopt(std::move(p_trav));
  if (!state.empty() || n == 0) d["state"] = adopt(std::move(state));
  return d;
}

// A per-point query over an N x 3 array, the GIL released. (bool: numpy's bool is one byte.)
template <class T, class F>
auto per_point(F f) {
  return [f](const PyMap& pm, py::handle points) {
    const std::vector<Eigen::Vector3d> p = to_points(points);
    py::array_t<T> out(py::ssize_t(p.size()));
    T* o = out.mutable_data();
    {
      py::gil_scoped_release nogil;
      std::lock_guard lock(pm.mutex);
      for (std::size_t i = 0; i < p.size(); ++i) o[i] = f(pm.map, p[i]);
    }
    return out;
  };
}

py::dict query_box(const PyMap& pm, py::handle lo_obj, py::handle hi_obj) {
  const Eigen::Vector3d lo = to_vec3(lo_obj, "box min"), hi = to_vec3(hi_obj, "box max");
  if (!(lo.array() <= hi.array()).all()) throw Error("box min must not exceed box max");
  std::vector<Eigen::Vector3i> keys;
  std::vector<Eigen::Vector3d> centers;
  std::vector<float> p_occ, p_trav;
  std::vector<std::uint8_t> state;
  {
    py::gil_scoped_release nogil;
    std::lock_guard lock(pm.mutex);
    const map::VdbMap& m = pm.map;
    // Keys as VdbMap::key (floor(p / voxel_size)), clamped to the int range a box can mean.
    const auto key = [&](const Eigen::Vector3d& p) {
      const Eigen::Array3d k = (p / m.config().voxel_size).array().floor().max(-double(1 << 30)).min(double(1 << 30));
      return Eigen::Vector3i(k.cast<int>().matrix());
    };
    const Eigen::Vector3i a = key(lo), b = key(hi);
    const Eigen::Array3d span = b.cast<double>().array() - a.cast<double>().array() + 1.0;
    const double cells = span.prod();
    const auto add = [&](const Eigen::Vector3i& k, std::int16_t l) {
      const Eigen::Vector3d c = m.center(k);
      keys.push_back(k), centers.push_back(c);
      p_occ.push_back(float(sylva::probability(double(l) / map::kLogOddsScale)));
      const std::optional<double> t = m.traversability_probability(c);
      p_trav.push_back(t ? float(*t) : std::numeric_limits<float>::quiet_NaN());
      state.push_back(std::uint8_t(m.state(k)));
    };
    if (cells <= double(m.num_known())) {  // walk the box
      for (int z = a.z(); z <= b.z(); ++z)
        for (int y = a.y(); y <= b.y(); ++y)
          for (int x = a.x(); x <= b.x(); ++x) {
            const Eigen::Vector3i k(x, y, z);
            if (const auto l = m.occupancy_logodds_fixed(k)) add(k, *l);
          }
    } else {  // walk the known voxels
      std::vector<std::pair<Eigen::Vector3i, std::int16_t>> in;
      m.for_each_known([&](const Eigen::Vector3i& k, std::int16_t l) {
        if ((k.array() >= a.array()).all() && (k.array() <= b.array()).all()) in.emplace_back(k, l);
      });
      std::sort(in.begin(), in.end(), [](const auto& p, const auto& q) {
        return std::tie(p.first.z(), p.first.y(), p.first.x()) < std::tie(q.first.z(), q.first.y(), q.first.x());
      });
      for (const auto& [k, l] : in) add(k, l);
    }
  }
  return voxel_arrays(std::move(keys), std::move(centers), std::move(p_occ), std::move(p_trav), std::move(state));
}

void bind_map(py::module_& m) {
  py::class_<PyMap>(m, "VdbMap",
                    "The occupancy + traversability map on OpenVDB (map::VdbMap, D4.4 §4): sparse, unbounded, one "
                    "resolution; save / load as .vdb.")
      .def(py::init([](py::handle config) {
             pipeline::SystemConfig sc;
             sc.map = section_of(config, &pipeline::SystemConfig::map);
             pipeline::validate(sc);
             return std::make_unique<PyMap>(map::VdbMap(sc.map));
           }),
           py::arg("config") = py::none())
      .def(
          "integrate",
          [](PyMap& pm, py::handle points, py::handle origin, py::object scores, py::object logits) {
            const std::vector<Eigen::Vector3d> p = to_points(points, "points_world");
            const Eigen::Vector3d o = to_vec3(origin, "origin");
            std::vector<float> l;
            if (!scores.is_none() && !logits.is_none()) throw Error("give scores or logits, not both");
            if (!scores.is_none()) {  // pipeline/map_stage.cpp: each score as the logit of its clamped value
              const std::vector<float> s = to_vector<float>(scores, "scores", py::ssize_t(p.size()));
              l.resize(s.size());
              for (std::size_t i = 0; i < s.size(); ++i)
                l[i] = std::isfinite(s[i]) ? map::score_logit(s[i], pm.map.config().score_clamp)
                                           : std::numeric_limits<float>::quiet_NaN();
            } else if (!logits.is_none()) {
              l = to_vector<float>(logits, "logits", py::ssize_t(p.size()));
            }
            map::IntegrationStats st;
            {
              py::gil_scoped_release nogil;
              std::lock_guard lock(pm.mutex);
              st = pm.map.integrate(p, o, l);
            }
            py::dict d;
            d["points"] = st.points, d["hit_voxels"] = st.hit_voxels, d["free_voxels"] = st.free_voxels;
            d["new_leaves"] = st.new_leaves, d["ray_steps"] = st.ray_steps;
            d["ms_rays"] = st.ms_rays, d["ms_merge"] = st.ms_merge, d["ms_hits"] = st.ms_hits, d["ms_apply"] = st.ms_apply;
            return d;
          },
          py::arg("points_world"), py::arg("origin"), py::arg("scores") = py::none(), py::kw_only(),
          py::arg("logits") = py::none(),
          "One scan in the world frame: points N x 3, the sensor origin, optionally a traversability score per point "
          "(0..1, NaN: none; fused as its clamped logit) or raw logits. Returns the integration stats. Releases the GIL.")
      .def("occupancy", per_point<double>([](const map::VdbMap& m, const Eigen::Vector3d& p) { return m.occupancy_probability(p); }),
           py::arg("points"), "Occupancy probability of the voxel of each point (0.5: unknown).")
      .def("traversability", per_point<double>([](const map::VdbMap& m, const Eigen::Vector3d& p) {
             return m.traversability_probability(p).value_or(std::numeric_limits<double>::quiet_NaN());
           }),
           py::arg("points"), "Traversability probability of the voxel of each point (NaN: no score fused).")
      .def("state", per_point<std::uint8_t>([](const map::VdbMap& m, const Eigen::Vector3d& p) { return std::uint8_t(m.state(p)); }),
           py::arg("points"), "Voxel state of each point: 0 unknown, 1 free, 2 occupied.")
      .def("traversable", per_point<bool>([](const map::VdbMap& m, const Eigen::Vector3d& p) { return m.traversable(p); }),
           py::arg("points"), "Occupied and p_traversability > 0.5, per point.")
      .def("query_box", &query_box, py::arg("min"), py::arg("max"),
           "Every known voxel whose key lies in the box [min, max] (world m): dict of keys (M x 3 int32), centers, "
           "p_occupancy, p_traversability (NaN: none), state.")
      .def(
          "occupied_voxels",
          [](const PyMap& pm) {
            std::vector<map::OccupiedVoxel> v;
            {
              py::gil_scoped_release nogil;
              std::lock_guard lock(pm.mutex);
              v = pm.map.occupied_voxels();
            }
            std::vector<Eigen::Vector3i> keys(v.size());
            std::vector<Eigen::Vector3d> centers(v.size());
            std::vector<float> po(v.size()), pt(v.size());
            for (std::size_t i = 0; i < v.size(); ++i)
              keys[i] = v[i].key, centers[i] = v[i].center, po[i] = v[i].p_occupancy, pt[i] = v[i].p_traversability;
            return voxel_arrays(std::move(keys), std::move(centers), std::move(po), std::move(pt), {});
          },
          "All occupied voxels (the order of map.ply): keys, centers, p_occupancy, p_traversability (0.5: no score).")
      .def("key", [](const PyMap& pm, py::handle p) {
        const Eigen::Vector3i k = pm.map.key(to_vec3(p, "point"));
        return py::array_t<int>(3, k.data());
      }, py::arg("point"))
      .def_property_readonly("num_known", [](const PyMap& pm) { std::lock_guard l(pm.mutex); return pm.map.num_known(); })
      .def_property_readonly("num_occupied", [](const PyMap& pm) { std::lock_guard l(pm.mutex); return pm.map.num_occupied(); })
      .def_property_readonly("memory_mb", [](const PyMap& pm) { std::lock_guard l(pm.mutex); return pm.map.memory_mb(); })
      .def_property_readonly("config", [](const PyMap& pm) { return pm.map.config(); })
      .def_property_readonly("voxel_size", [](const PyMap& pm) { return pm.map.config().voxel_size; })
      .def("save", [](const PyMap& pm, const std::string& path) {
        py::gil_scoped_release nogil;
        std::lock_guard lock(pm.mutex);
        pm.map.save(path);
      }, py::arg("path"), "OpenVDB .vdb with the grids occupancy and traversability (atomic).")
      .def_static("load", [](const std::string& path) {
        py::gil_scoped_release nogil;
        return std::make_unique<PyMap>(map::VdbMap::load(path));
      }, py::arg("path"), "A map saved by save() or `sylva map` (map.vdb).");
}

// ---------------------------------------------------------------------------------------------
// SemanticGrid

struct PyGrid {
  grid::SemanticGrid grid;
  mutable std::mutex mutex;
  PyGrid(const grid::GridConfig& c, double h) : grid(c, h) {}
};

py::array_t<float> unwrapped(const grid::GridMap& m, int layer) {
  std::vector<float> v = m.unwrapped(layer);
  return adopt(std::move(v), {py::ssize_t(m.size()), py::ssize_t(m.size())});
}

// A window position the grid's int lattice can hold (move_to loops over the cells it shifts).
Eigen::Vector2d grid_xy(const PyGrid& g, const Eigen::Vector2d& xy, const char* what) {
  if (!xy.allFinite() || (xy.array().abs() / g.grid.map().resolution()).maxCoeff() > double(1 << 30))
    throw Error(std::string(what) + " must be finite and within the grid's lattice (|x| / resolution < 2^30)");
  return xy;
}

void bind_grid(py::module_& m) {
  py::class_<PyGrid>(m, "SemanticGrid",
                     "The semantic-geometric grid of Overcoming Nature §IV (grid::SemanticGrid): a robot-centred "
                     "rolling window of named float32 layers. Per step: integrate() per LiDAR, then update(base).")
      .def(py::init([](py::handle config, double robot_height) {
             const grid::GridConfig c = section_of(config, &pipeline::SystemConfig::grid);
             grid::validate(c);
             if (!(robot_height > 0) && !(c.robot_height > 0))
               throw Error("no robot height: set grid.robot_height or robot_height=");
             return std::make_unique<PyGrid>(c, robot_height);
           }),
           py::arg("config") = py::none(), py::arg("robot_height") = 0.0)
      .def(
          "integrate",
          [](PyGrid& g, py::handle points, py::handle origin, py::object labels, py::object confidence) {
            PointCloud c;
            c.xyz = to_points(points, "points_world");
            if (!labels.is_none()) c.label = to_vector<std::uint16_t>(labels, "labels", py::ssize_t(c.size()));
            if (!confidence.is_none()) {
              const std::vector<double> v = to_vector<double>(confidence, "confidence", py::ssize_t(c.size()));
              c.add_extra("confidence").values = v;
            }
            const Eigen::Vector3d o = to_vec3(origin, "origin");
            py::gil_scoped_release nogil;
            std::lock_guard lock(g.mutex);
            g.grid.integrate(c, o);
          },
          py::arg("points_world"), py::arg("origin"), py::arg("labels") = py::none(), py::arg("confidence") = py::none(),
          "Adds one sensor's cloud (world frame) seen from origin to this step; labels: sylva class ids (uint16, 0 "
          "unknown), confidence 0..1; without labels only the geometry.")
      .def(
          "update",
          [](PyGrid& g, py::handle base) {
            const Eigen::Vector3d b = to_vec3(base, "base_position");
            grid_xy(g, b.head<2>(), "base_position");
            py::gil_scoped_release nogil;
            std::lock_guard lock(g.mutex);
            g.grid.update(b);
          },
          py::arg("base_position"), "Moves the window to the base, then runs every layer update on this step's points.")
      .def(
          "move_to",
          [](PyGrid& g, py::handle xy) {
            const std::vector<double> v = to_vector<double>(xy, "xy", 2);
            const Eigen::Vector2d p = grid_xy(g, Eigen::Vector2d(v[0], v[1]), "xy");
            std::lock_guard lock(g.mutex);
            g.grid.map().move_to(p);
          },
          py::arg("xy"), "Recentres the window on the cell holding xy (world m) without an update.")
      .def(
          "layers",
          [](const PyGrid& g, bool all) {
            std::lock_guard lock(g.mutex);
            const grid::GridMap& m = g.grid.map();
            py::dict d;
            for (const std::string& n : m.layer_names())
              if (all || (n.rfind("log_odds_", 0) != 0 && n != "elevation_scan")) d[py::str(n)] = unwrapped(m, m.layer(n));
            return d;
          },
          py::arg("all") = false,
          "Dict name -> n x n float32 array in window order (row = y, column = x from origin(); NaN unknown): the "
          "layers `sylva grid` writes (all=True adds the per-class log-odds). Each is a copy (the storage is circular).")
      .def(
          "layer",
          [](const PyGrid& g, const std::string& name) {
            std::lock_guard lock(g.mutex);
            return unwrapped(g.grid.map(), g.grid.map().layer(name));
          },
          py::arg("name"))
      .def_property_readonly("layer_names", [](const PyGrid& g) { return g.grid.map().layer_names(); })
      .def_property_readonly("origin", [](const PyGrid& g) {
        const Eigen::Vector2i& o = g.grid.map().origin();
        return py::array_t<int>(2, o.data());
      }, "Lattice index of the window's lowest cell; world metres: origin * resolution.")
      .def_property_readonly("resolution", [](const PyGrid& g) { return g.grid.map().resolution(); })
      .def_property_readonly("size", [](const PyGrid& g) { return g.grid.map().size(); })
      .def_property_readonly("steps", [](const PyGrid& g) { return g.grid.steps(); })
      .def_property_readonly("robot_height", [](const PyGrid& g) { return g.grid.robot_height(); })
      .def_property_readonly("config", [](const PyGrid& g) { return g.grid.config(); });
}

}  // namespace

void bind_modules(py::module_& m) {
  bind_odometry(m);
  bind_classifier(m);
  bind_map(m);
  bind_grid(m);
}

}  // namespace sylva::python
