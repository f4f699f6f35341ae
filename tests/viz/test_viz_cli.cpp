// The figures and report.html of `sylva run` (issue 11), and `sylva view`: what it serves (the
// map points against map.ply read back independently), path escapes refused, clean SIGINT stop,
// one-line errors for a missing DIR and a busy port.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sylva/io/image.hpp"
#include "sylva/io/ply.hpp"
#include "viz_run.hpp"

namespace fs = std::filesystem;
using sylva::testing::TempDir;
using sylva::testing::slurp;

namespace {

// GET path from 127.0.0.1:port: {status, body}.
std::pair<int, std::string> http_get(int port, const std::string& path) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET, a.sin_port = htons(std::uint16_t(port)), a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return {-1, ""};
  const std::string req = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ::send(s, req.data(), req.size(), 0);
  std::string r;
  char buf[65536];
  for (ssize_t n; (n = ::recv(s, buf, sizeof buf, 0)) > 0;) r.append(buf, std::size_t(n));
  ::close(s);
  const std::size_t body = r.find("\r\n\r\n");
  if (r.size() < 12 || body == std::string::npos) return {-1, r};
  return {std::stoi(r.substr(9, 3)), r.substr(body + 4)};
}

// `sylva view ARGS` in the background; the port it printed (0 when it printed none in 20 s).
struct ViewServer {
  pid_t pid = -1;
  int port = 0;
  ViewServer(const std::string& args, const TempDir& dir) {
    const std::string log = dir.file("view.log");
    pid = fork();
    if (pid == 0) {
      std::freopen(log.c_str(), "w", stdout);
      std::freopen(log.c_str(), "a", stderr);
      execl("/bin/sh", "sh", "-c", ("exec " + std::string(SYLVA_BINARY) + " view " + args).c_str(), nullptr);
      _exit(127);
    }
    for (int i = 0; i < 200 && !port; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      const std::string text = slurp(log);
      const std::size_t p = text.find("127.0.0.1:");
      if (p != std::string::npos && text.find('/', p) != std::string::npos) port = std::atoi(text.c_str() + p + 10);
    }
  }
  int stop() {  // SIGINT; the exit status
    kill(pid, SIGINT);
    int status = 0;
    waitpid(pid, &status, 0);
    pid = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  ~ViewServer() {
    if (pid > 0) kill(pid, SIGKILL), waitpid(pid, nullptr, 0);
  }
};

}  // namespace

TEST(VizCli, RunWritesFiguresAndReportHtml) {
  const std::string& out = sylva::testing::viz_run_output();
  for (const char* f : {"figures/traversability.png", "figures/occupancy.png", "figures/trajectory.png", "map/merged.png",
                        "map/elevation_vs_merged.png", "map/slope_merged.png", "map/obstacle_class.png", "report.html"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  const sylva::io::Image8 im = sylva::io::read_png(out + "/figures/trajectory.png");
  EXPECT_GT(im.width, 300);
  const std::string html = slurp(out + "/report.html");
  const nlohmann::json r = nlohmann::json::parse(slurp(out + "/report.json"));
  char hz[32];
  std::snprintf(hz, sizeof hz, "%.2f Hz", r["hz"].get<double>());
  EXPECT_NE(html.find(hz), std::string::npos) << hz;
  EXPECT_NE(html.find("Trajectory error over distance"), std::string::npos);  // the run has ground truth
  EXPECT_NE(html.find("figures/trajectory.png"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
}

TEST(VizCli, ViewServesTheMapAndStopsOnSigint) {
  const std::string& out = sylva::testing::viz_run_output();
  TempDir dir;
  ViewServer server(out + " --port 0", dir);
  ASSERT_GT(server.port, 0) << slurp(dir.file("view.log"));
  const auto [status, body] = http_get(server.port, "/api/scene.json");
  ASSERT_EQ(status, 200);
  const nlohmann::json scene = nlohmann::json::parse(body);
  const std::size_t voxels = sylva::io::read_ply(out + "/map.ply").cloud.size();
  EXPECT_EQ(scene["points"]["total"].get<std::size_t>(), voxels);
  EXPECT_EQ(scene["trajectory"].size(), 10u);
  EXPECT_TRUE(scene.contains("truth"));
  EXPECT_TRUE(scene.contains("grid"));
  const auto points = http_get(server.port, "/api/points.bin");
  EXPECT_EQ(points.second.size(), scene["points"]["count"].get<std::size_t>() * 5 * sizeof(float));
  EXPECT_EQ(http_get(server.port, "/").first, 200);
  EXPECT_EQ(http_get(server.port, "/node_modules/three/build/three.module.js").first, 200);
  EXPECT_EQ(http_get(server.port, "/files/report.html").first, 200);
  EXPECT_EQ(http_get(server.port, "/files/../../etc/passwd").first, 404);
  EXPECT_EQ(http_get(server.port, "/missing.js").first, 404);
  EXPECT_EQ(server.stop(), 0);
  EXPECT_NE(slurp(dir.file("view.log")).find("sylva view: stopped"), std::string::npos);
}

TEST(VizCli, ViewDecimatesLargeMaps) {
  const std::string& out = sylva::testing::viz_run_output();
  TempDir dir;
  ViewServer server(out + " --port 0 --max-points 2000", dir);
  ASSERT_GT(server.port, 0) << slurp(dir.file("view.log"));
  const nlohmann::json scene = nlohmann::json::parse(http_get(server.port, "/api/scene.json").second);
  EXPECT_LE(scene["points"]["count"].get<std::size_t>(), 2000u);
  EXPECT_GT(scene["points"]["count"].get<std::size_t>(), 100u);
  EXPECT_GT(scene["points"]["cell_m"].get<double>(), 0.1);
  EXPECT_EQ(server.stop(), 0);
}

TEST(VizCli, ViewErrors) {
  TempDir dir;
  EXPECT_EQ(sylva::testing::sylva_cli("view " + dir.file("none"), dir), 1);
  EXPECT_NE(slurp(dir.file("log")).find("sylva: error: no such output directory"), std::string::npos);
  fs::create_directories(dir.file("empty"));
  EXPECT_EQ(sylva::testing::sylva_cli("view " + dir.file("empty") + " --port 0", dir), 1);
  EXPECT_NE(slurp(dir.file("log")).find("sylva: error: no sylva outputs"), std::string::npos) << slurp(dir.file("log"));
  // A port someone listens on.
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET, a.sin_port = 0, a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(s, 1), 0);
  socklen_t len = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  const std::string port = std::to_string(ntohs(a.sin_port));
  EXPECT_EQ(sylva::testing::sylva_cli("view " + sylva::testing::viz_run_output() + " --port " + port, dir), 1);
  const std::string log = slurp(dir.file("log"));
  EXPECT_NE(log.find("sylva: error: port already in use (127.0.0.1:" + port + ")"), std::string::npos) << log;
  ::close(s);
}
