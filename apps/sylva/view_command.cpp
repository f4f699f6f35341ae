#include "view_command.hpp"

#include "interrupt.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/ply.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/viz/decimate.hpp"
#include "sylva/viz/trajectory_error.hpp"

namespace sylva::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {


// What the page fetches: /api/scene.json (everything but the points) and /api/points.bin.
struct Scene {
  json meta;
  std::string points;  // float32 x y z p_trav p_occ per point, little-endian (x86)
};

json positions(const std::vector<SE3>& poses) {
  json a = json::array();
  for (const SE3& T : poses) a.push_back({T.translation().x(), T.translation().y(), T.translation().z()});
  return a;
}

json matrix_rows(const SE3& T) {
  const Eigen::Matrix4d M = T.matrix();
  json a = json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.push_back(M(r, c));
  return a;
}

Scene load_scene(const fs::path& dir, std::size_t max_points) {
  Scene s;
  json& m = s.meta;
  m["dir"] = dir.string();
  json report = json::object();
  if (fs::exists(dir / "report.json")) report = json::parse(read_file((dir / "report.json").string()), nullptr, false);
  if (report.is_discarded()) throw Error("report.json is not valid JSON", (dir / "report.json").string());
  m["report"] = report;
  bool any = false;
  if (fs::exists(dir / "map.ply")) {
    const PointCloud c = io::read_ply((dir / "map.ply").string()).cloud;
    const ExtraField *trav = c.extra("p_trav"), *occ = c.extra("p_occ");
    double voxel = 0.1;
    if (report.contains("map") && report["map"].contains("voxel_size_m")) voxel = report["map"]["voxel_size_m"].get<double>();
    const viz::Decimation d = viz::decimate(c.xyz, max_points, voxel);
    std::vector<float> buf;
    buf.reserve(d.kept.size() * 5);
    for (std::size_t i : d.kept)
      buf.insert(buf.end(), {float(c.xyz[i].x()), float(c.xyz[i].y()), float(c.xyz[i].z()), trav ? float(trav->values[i]) : 0.5f,
                             occ ? float(occ->values[i]) : 1.f});
    s.points.assign(reinterpret_cast<const char*>(buf.data()), buf.size() * sizeof(float));
    m["points"] = {{"count", d.kept.size()}, {"total", c.size()}, {"cell_m", d.cell_m}, {"stride", 5}};
    any = true;
  }
  std::optional<io::Trajectory> est;
  if (fs::exists(dir / "trajectory.tum")) {
    est = io::read_tum((dir / "trajectory.tum").string());
    m["trajectory"] = positions(est->poses);
    any = true;
  }
  // The simulator's truth and rasters, through the input that report.json names.
  const std::string input = report.value("input", std::string());
  SE3 truth_to_est;
  if (!input.empty() && est && report.value("poses", std::string()) != "gt" && fs::exists(fs::path(input) / "gt/poses_scan_end.tum")) {
    if (const auto a = viz::align_truth(io::read_tum((fs::path(input) / "gt/poses_scan_end.tum").string()), *est)) {
      m["truth"] = positions(a->truth.poses);
      truth_to_est = a->truth_to_estimate_at_start;  // the grid rasters were anchored so (run_command.cpp)
    }
  }
  if (fs::is_directory(dir / "map") && !input.empty() && fs::exists(fs::path(input) / "sequence.yaml")) {
    const io::RasterMeta r = io::read_sequence_meta(input).raster;
    json layers = json::array();
    for (const char* name : {"merged", "elevation", "ground"})
      if (fs::exists(dir / "map" / (std::string(name) + ".npy"))) layers.push_back(name);
    if (!layers.empty()) {
      m["grid"] = {{"rows", r.rows}, {"cols", r.cols}, {"origin_x", r.origin_x}, {"origin_y", r.origin_y},
                   {"resolution", r.resolution}, {"layers", layers}, {"transform", matrix_rows(truth_to_est)}};
      any = true;
    }
  }
  if (!any) throw Error("no sylva outputs to show (map.ply, trajectory.tum or map/*.npy)", dir.string());
  return s;
}

std::string content_type(const fs::path& p) {
  static const std::map<std::string, std::string> types = {
      {".html", "text/html; charset=utf-8"}, {".js", "text/javascript"}, {".mjs", "text/javascript"},
      {".css", "text/css"}, {".json", "application/json"}, {".png", "image/png"}, {".svg", "image/svg+xml"}};
  const auto it = types.find(p.extension().string());
  return it == types.end() ? "application/octet-stream" : it->second;
}

void send_all(int fd, const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return;  // the browser went away
    sent += std::size_t(n);
  }
}

void respond(int fd, int status, const std::string& type, const std::string& body, bool head) {
  const char* reason = status == 200 ? "OK" : status == 404 ? "Not Found" : status == 405 ? "Method Not Allowed" : "Bad Request";
  send_all(fd, "HTTP/1.1 " + std::to_string(status) + " " + reason + "\r\nContent-Type: " + type +
                   "\r\nContent-Length: " + std::to_string(body.size()) + "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n" +
                   (head ? std::string() : body));
}

// A file below root for a URL path (no "..", no absolute escape); nullopt otherwise.
std::optional<fs::path> below(const fs::path& root, const std::string& rel) {
  const fs::path p = fs::path(rel).lexically_normal();
  if (p.empty() || p.is_absolute() || *p.begin() == "..") return std::nullopt;
  const fs::path f = root / p;
  std::error_code ec;
  if (!fs::is_regular_file(f, ec)) return std::nullopt;
  return f;
}

void serve(int fd, const Scene& scene, const fs::path& web, const fs::path& dir) {
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::string req;
  char buf[4096];
  while (req.find("\r\n\r\n") == std::string::npos && req.size() < 65536) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) return;
    req.append(buf, std::size_t(n));
  }
  const std::size_t sp1 = req.find(' '), sp2 = req.find(' ', sp1 + 1);
  if (sp1 == std::string::npos || sp2 == std::string::npos) return respond(fd, 400, "text/plain", "bad request\n", false);
  const std::string method = req.substr(0, sp1);
  std::string path = req.substr(sp1 + 1, sp2 - sp1 - 1);
  path = path.substr(0, path.find('?'));
  const bool head = method == "HEAD";
  if (method != "GET" && !head) return respond(fd, 405, "text/plain", "GET only\n", false);
  if (path == "/") path = "/index.html";
  if (path == "/api/scene.json") return respond(fd, 200, "application/json", scene.meta.dump(), head);
  if (path == "/api/points.bin") return respond(fd, 200, "application/octet-stream", scene.points, head);
  std::optional<fs::path> f;
  if (path.rfind("/files/", 0) == 0) f = below(dir, path.substr(7));  // the run's own files: report.html, PNGs, .npy
  else f = below(web, path.substr(1));
  if (!f) return respond(fd, 404, "text/plain", "not found: " + path + "\n", head);
  respond(fd, 200, content_type(*f), read_file(f->string()), head);
}

fs::path default_web_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("viewer") : exe.parent_path() / "viewer";  // <build>/viewer (web/setup.sh)
}

}  // namespace

int run_view(const ViewArgs& args) {
  const fs::path dir(args.dir);
  if (!fs::is_directory(dir)) throw Error("no such output directory", args.dir);
  const fs::path web = args.web.empty() ? default_web_dir() : fs::path(args.web);
  if (!fs::exists(web / "index.html")) throw Error("viewer page not found (index.html; build the sylva_web target, or --web DIR)", web.string());
  if (!fs::exists(web / "node_modules/three/build/three.module.js"))
    throw Error("three.js not installed beside the viewer page (the build runs npm ci in web/)", web.string());
  if (args.port < 0 || args.port > 65535) throw Error("--port must be 0..65535", std::to_string(args.port));
  const Scene scene = load_scene(dir, args.max_points);

  const int sock = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (sock < 0) throw Error(std::string("cannot open a socket: ") + std::strerror(errno), "127.0.0.1");
  const int one = 1;
  setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);  // restart at once; a live listener still blocks the port
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(std::uint16_t(args.port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(sock, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(sock, 16) != 0) {
    const int e = errno;
    ::close(sock);
    throw Error(e == EADDRINUSE ? "port already in use" : std::string("cannot listen: ") + std::strerror(e),
                "127.0.0.1:" + std::to_string(args.port));
  }
  socklen_t len = sizeof addr;
  getsockname(sock, reinterpret_cast<sockaddr*>(&addr), &len);

  const InterruptGuard interrupt;
  std::printf("sylva view: %s on http://127.0.0.1:%d/ (%zu of %zu map points; Ctrl-C to stop)\n", args.dir.c_str(),
              int(ntohs(addr.sin_port)), std::size_t(scene.meta.value("/points/count"_json_pointer, 0)),
              std::size_t(scene.meta.value("/points/total"_json_pointer, 0)));
  std::fflush(stdout);
  while (!interrupt.stop().load()) {
    pollfd p{sock, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) continue;  // timeout or EINTR: check the flag
    const int fd = ::accept4(sock, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    try {
      serve(fd, scene, web, dir);
    } catch (const Error& e) {  // a file that vanished: this request fails, the server goes on
      std::fprintf(stderr, "sylva: warning: %s\n", e.message().c_str());
    }
    ::close(fd);
  }
  ::close(sock);
  std::printf("sylva view: stopped\n");
  return 0;
}

}  // namespace sylva::app
