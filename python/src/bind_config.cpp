// Config objects (issue 25): one Python class per C++ config struct, its attributes generated from
// the struct's visit() (the same names as the YAML keys), nested sections as attributes that edit
// the parent in place, and the same YAML in and out as the CLI (core/config.hpp).
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "bindings.hpp"
#include "common.hpp"
#include "sylva/core/config.hpp"
#include "sylva/pipeline/system_config.hpp"

namespace sylva::python {
namespace {

template <class T>
using is_section = config_detail::is_section<T>;

// The field names of T in visit() order.
template <class T>
struct Names {
  std::vector<std::string> names;
  template <class F>
  void operator()(const char* name, F&) { names.emplace_back(name); }
};

template <class T>
const std::vector<std::string>& field_names() {
  static const std::vector<std::string> names = [] {
    T probe{};
    Names<T> n;
    probe.visit(n);
    return n.names;
  }();
  return names;
}

// Adds one property per field: the field's byte offset in a probe object locates it in any T.
template <class T>
struct Registrar {
  py::class_<T>& cls;
  T& probe;
  template <class F>
  void operator()(const char* name, F& field) {
    const std::ptrdiff_t off = reinterpret_cast<char*>(&field) - reinterpret_cast<char*>(&probe);
    auto at = [off](T& t) -> F& { return *reinterpret_cast<F*>(reinterpret_cast<char*>(&t) + off); };
    if constexpr (is_section<F>::value) {
      cls.def_property(
          name, py::cpp_function([at](T& t) -> F& { return at(t); }, py::return_value_policy::reference_internal),
          py::cpp_function([at](T& t, const F& v) { at(t) = v; }));
    } else {
      cls.def_property(
          name, [at](T& t) { return at(t); }, [at](T& t, const F& v) { at(t) = v; });
    }
  }
};

py::object to_dict_of(py::handle self, const std::vector<std::string>& names) {
  py::dict d;
  for (const std::string& n : names) {
    py::object v = self.attr(n.c_str());
    d[py::str(n)] = py::hasattr(v, "to_dict") ? v.attr("to_dict")() : v;
  }
  return d;
}

// Sets attributes from a dict (nested dicts into sections); unknown keys are the library's error.
void set_from(py::handle self, const py::dict& values, const std::vector<std::string>& names, const std::string& where) {
  for (const auto& [k, v] : values) {
    const std::string key = py::str(k);
    bool known = false;
    for (const std::string& n : names) known = known || n == key;
    if (!known) throw Error("unknown config key '" + key + "'", where);
    py::object cur = self.attr(key.c_str());
    if (py::isinstance<py::dict>(v) && py::hasattr(cur, "update")) cur.attr("update")(v);
    else self.attr(key.c_str()) = v;
  }
}

template <class T>
py::class_<T> bind_section(py::module_& m, const char* name, const char* doc) {
  py::class_<T> cls(m, name, doc);
  {
    T probe{};
    Registrar<T> r{cls, probe};
    probe.visit(r);
  }
  const std::string cname = name;
  cls.def(py::init([cname](py::kwargs kw) {
            auto t = std::make_unique<T>();
            py::object self = py::cast(t.get(), py::return_value_policy::reference);
            set_from(self, kw, field_names<T>(), cname);
            return t;
          }),
          "Defaults as the C++ struct has them; keyword arguments override fields (nested sections as dicts).")
      .def("update", [cname](py::object self, const py::dict& values) { set_from(self, values, field_names<T>(), cname); },
           py::arg("values"), "Sets fields from a dict (nested dicts update sections); an unknown key raises ValueError.")
      .def("to_yaml", [](const T& t) { return to_yaml(t); }, "This section as YAML, the text the CLI's --config reads.")
      .def_static(
          "from_yaml",
          [](const std::string& text) {
            T t{};
            apply_config(parse_yaml(text, "<string>"), t, "<string>");
            return t;
          },
          py::arg("text"), "Defaults overridden by YAML text (unknown keys raise ValueError naming them).")
      .def_static(
          "load",
          [](const std::string& path) {
            if constexpr (std::is_same_v<T, pipeline::SystemConfig>) return pipeline::load_system_config(path);
            else return load_config<T>(path);
          },
          py::arg("path"),
          std::is_same_v<T, pipeline::SystemConfig> ? "Defaults overridden by a YAML file, validated (the CLI's --config)."
                                                     : "Defaults overridden by a YAML file.")
      .def("to_dict", [](py::object self) { return to_dict_of(self, field_names<T>()); }, "Fields as a (nested) dict.")
      .def_property_readonly_static("fields", [](py::object) { return field_names<T>(); }, "Field names in YAML order.")
      .def("__eq__", [](const T& a, const T& b) { return to_yaml(a) == to_yaml(b); })
      .def("__copy__", [](const T& t) { return T(t); })
      .def("__deepcopy__", [](const T& t, py::dict) { return T(t); })
      .def("copy", [](const T& t) { return T(t); }, "An independent copy.")
      .def("__repr__", [cname](py::object self) {
        return cname + "(" + py::str(to_dict_of(self, field_names<T>())).cast<std::string>() + ")";
      });
  return cls;
}

}  // namespace

void bind_config(py::module_& m) {
  bind_section<odometry::OdometryConfig>(m, "OdometryConfig", "LiDAR-inertial odometry settings (odometry/config.hpp, D4.4 §2).");
  bind_section<learning::NetConfig>(m, "NetConfig", "A new network's shape (learning/config.hpp); a trained model carries its own.");
  bind_section<learning::TrainConfig>(m, "TrainConfig", "Training settings (learning/config.hpp).");
  bind_section<map::MapWindowConfig>(m, "MapWindowConfig", "The map's rolling window (map/config.hpp, issue 22).");
  bind_section<map::MapConfig>(m, "MapConfig", "Occupancy + traversability map settings (map/config.hpp, D4.4 §4).");
  bind_section<fusion::FusionConfig>(m, "FusionConfig", "Camera-LiDAR fusion settings (fusion/fusion.hpp).");
  bind_section<fusion::NoiseConfig>(m, "NoiseConfig", "Ground-truth segmentation noise (fusion/segmentation.hpp).");
  bind_section<fusion::DnnConfig>(m, "DnnConfig", "OpenCV DNN segmentation back end (fusion/segmentation.hpp).");
  bind_section<fusion::SegmentationConfig>(m, "SegmentationConfig", "Image segmentation settings (fusion/segmentation.hpp).");
  bind_section<grid::ElevationMapConfig>(m, "ElevationMapConfig", "The baseline elevation map (grid/config.hpp).");
  bind_section<grid::GridConfig>(m, "GridConfig", "Semantic grid settings (grid/config.hpp, Overcoming Nature §IV).");
  bind_section<pipeline::RunnerConfig>(m, "RunnerConfig", "The threaded runner (pipeline/runner.hpp).");
  auto sys = bind_section<pipeline::SystemConfig>(
      m, "Config", "The whole system's config (pipeline/system_config.hpp): one section per module, the YAML of `sylva config`.");
  sys.def("validate", [](const pipeline::SystemConfig& c) { pipeline::validate(c); },
          "Raises ValueError naming the first key whose value cannot work (as the CLI does).");
  m.def("default_config_yaml", &pipeline::default_config_yaml, "The full default YAML (`sylva config`).");
}

}  // namespace sylva::python
