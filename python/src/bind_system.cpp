// The CLI's commands as calls (issue 25): sylva.run -> pipeline::run_command (report.json as a
// dict), sylva.simulate -> sim::simulate_sequence. Both release the GIL; warnings and notes the
// library reports become Python warnings after the call.
#include <atomic>
#include <csignal>
#include <mutex>

#include "bindings.hpp"
#include "common.hpp"
#include "sylva/pipeline/system.hpp"
#include "sylva/sim/sequence.hpp"

namespace sylva::python {
namespace {

pipeline::Command command_of(const std::string& c) {
  using pipeline::Command;
  for (Command k : {Command::Odometry, Command::Classify, Command::Fuse, Command::Map, Command::Grid, Command::Run})
    if (c == pipeline::to_string(k)) return k;
  throw Error("command must be odometry, classify, fuse, map, grid or run", c);
}

// Messages from the library's threads, emitted as Python warnings once the call is back.
struct Messages {
  std::mutex mutex;
  std::vector<std::pair<bool, std::string>> items;  // (warning?, text)
  void add(bool warning, const std::string& s) {
    std::lock_guard lock(mutex);
    items.emplace_back(warning, s);
  }
  void emit() {
    py::object warn = py::module_::import("warnings").attr("warn");
    py::object runtime = py::module_::import("builtins").attr("RuntimeWarning");
    py::object user = py::module_::import("builtins").attr("UserWarning");
    for (const auto& [w, s] : items) warn(s, w ? runtime : user, 1);
  }
};

py::object json_to_py(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

py::dict run(const std::string& input, const std::string& out, const std::string& command, py::object config,
             const std::string& poses, const std::string& scores, const std::string& semantics, const std::string& model,
             bool use_imu, bool grid, bool camera, bool evaluate, const std::string& mcap, std::size_t frames,
             const std::string& lidar_topic, const std::string& imu_topic, const std::string& meta, py::object T_base_lidar,
             std::size_t queue) {
  pipeline::SystemRequest r;
  r.command = command_of(command);
  r.input = input, r.out = out;
  if (config.is_none()) r.config = pipeline::SystemConfig{};
  else if (py::isinstance<py::str>(config)) r.config = pipeline::load_system_config(config.cast<std::string>());
  else if (py::isinstance<pipeline::SystemConfig>(config)) r.config = config.cast<pipeline::SystemConfig>();
  else if (py::isinstance<py::dict>(config)) {
    py::object c = py::module_::import("sylva._sylva").attr("Config")();
    c.attr("update")(config);
    r.config = c.cast<pipeline::SystemConfig>();
  } else {
    throw Error("config must be a sylva.Config, a dict, a YAML path or None");
  }
  r.poses = poses, r.scores = scores, r.semantics = semantics, r.model = model;
  r.use_imu = use_imu, r.grid = grid, r.camera = camera, r.evaluate = evaluate, r.mcap = mcap, r.max_frames = frames;
  r.source.lidar_topic = lidar_topic, r.source.imu_topic = imu_topic, r.source.ouster_metadata = meta;
  if (py::isinstance<py::str>(T_base_lidar)) r.source.T_base_lidar = pipeline::parse_pose(T_base_lidar.cast<std::string>());
  else if (!T_base_lidar.is_none()) r.source.T_base_lidar = to_se3(T_base_lidar, "T_base_lidar");
  if (queue > 0) r.config.runner.queue_capacity = queue;
  // fuse on a sequence's own camera (the CLI's finish_request); a single scan's image options are the CLI's.
  r.source.camera.labels_are_sylva = r.config.segmentation.backend == "ground-truth";
  Messages messages;
  pipeline::SystemCallbacks cb;
  cb.warning = [&messages](const std::string& s) { messages.add(true, s); };
  cb.note = [&messages](const std::string& s) { messages.add(false, s); };
  nlohmann::json report;
  {
    py::gil_scoped_release nogil;
    report = pipeline::run_command(r, cb);
  }
  messages.emit();
  return json_to_py(report);
}

}  // namespace

void bind_system(py::module_& m) {
  m.def("run", &run, py::arg("input"), py::arg("out"), py::kw_only(), py::arg("command") = "run",
        py::arg("config") = py::none(), py::arg("poses") = "auto", py::arg("scores") = "auto",
        py::arg("semantics") = "auto", py::arg("model") = "", py::arg("use_imu") = true, py::arg("grid") = true,
        py::arg("camera") = true, py::arg("evaluate") = true, py::arg("mcap") = "", py::arg("frames") = 0,
        py::arg("lidar_topic") = "", py::arg("imu_topic") = "", py::arg("meta") = "", py::arg("T_base_lidar") = py::none(),
        py::arg("queue") = 0,
        "A CLI command as a call (pipeline::run_command): writes its outputs into out and returns report.json as a dict.");
  m.def(
      "simulate",
      [](const std::string& out, const std::string& preset, int frames, std::uint64_t seed, bool camera,
         const std::string& lidar, bool loop) {
        sim::SimulateOptions o;
        o.out = out, o.preset = preset, o.frames = frames, o.seed = seed, o.camera = camera, o.lidar = lidar, o.loop = loop;
        if (frames < 1) throw Error("frames must be at least 1");
        sim::SimulateSummary s;
        {
          py::gil_scoped_release nogil;
          s = sim::simulate_sequence(o);
        }
        py::dict d;
        d["out"] = out, d["frames"] = s.frames, d["points"] = s.points, d["imu_samples"] = s.imu_samples;
        d["images"] = s.images, d["duration_s"] = s.duration_s, d["path_length_m"] = s.path_length_m;
        d["world_s"] = s.world_s, d["lidar_s"] = s.lidar_s, d["camera_s"] = s.camera_s, d["total_s"] = s.total_s;
        return d;
      },
      py::arg("out"), py::kw_only(), py::arg("preset") = "ugv-trail", py::arg("frames") = 100, py::arg("seed") = 1,
      py::arg("camera") = false, py::arg("lidar") = "", py::arg("loop") = false,
      "Simulates a sylva sequence with ground truth into out (`sylva simulate`); returns its summary.");
}

}  // namespace sylva::python
