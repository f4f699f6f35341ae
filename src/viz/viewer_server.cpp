#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/viz/viewer.hpp"

namespace sylva::viz {
namespace fs = std::filesystem;

namespace {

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

void answer(int fd, const ViewerScene& scene, const fs::path& web, const fs::path& dir) {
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

int listen_on_loopback(int port) {
  const int sock = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (sock < 0) throw Error(std::string("cannot open a socket: ") + std::strerror(errno), "127.0.0.1");
  const int one = 1;
  setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);  // restart at once; a live listener still blocks the port
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(std::uint16_t(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(sock, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(sock, 16) != 0) {
    const int e = errno;
    ::close(sock);
    throw Error(e == EADDRINUSE ? "port already in use" : std::string("cannot listen: ") + std::strerror(e),
                "127.0.0.1:" + std::to_string(port));
  }
  return sock;
}

}  // namespace

ViewerServer::ViewerServer(ViewerScene scene, std::string web_dir, std::string out_dir, int port)
    : scene_(std::move(scene)), web_(std::move(web_dir)), dir_(std::move(out_dir)) {
  if (port < 0 || port > 65535) throw Error("--port must be 0..65535", std::to_string(port));
  socket_ = listen_on_loopback(port);
  sockaddr_in addr{};
  socklen_t len = sizeof addr;
  getsockname(socket_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = int(ntohs(addr.sin_port));
}

ViewerServer::~ViewerServer() {
  if (socket_ >= 0) ::close(socket_);
}

void ViewerServer::serve(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& warning) {
  while (!stop.load()) {
    pollfd p{socket_, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) continue;  // timeout or EINTR: check the flag
    const int fd = ::accept4(socket_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    try {
      answer(fd, scene_, web_, dir_);
    } catch (const Error& e) {  // a file that vanished: this request fails, the server goes on
      warning(e.message());
    }
    ::close(fd);
  }
}

std::string default_viewer_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? "viewer" : (exe.parent_path() / "viewer").string();  // <build>/viewer (web/setup.sh)
}

}  // namespace sylva::viz
