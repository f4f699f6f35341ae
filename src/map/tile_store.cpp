// The window's tile files (tile_store.hpp).
#include "tile_store.hpp"

#include <algorithm>
#include <atomic>
#include <filesystem>

#include <unistd.h>

#include "sylva/core/error.hpp"

namespace sylva::map {

namespace fs = std::filesystem;

namespace {

std::string tile_name(const VoxelKey& t) {
  return "tile_" + std::to_string(t.x()) + "_" + std::to_string(t.y()) + "_" + std::to_string(t.z()) + ".vdb";
}

// A fresh directory for this process's map (several maps per process get one each).
std::string make_temporary_dir() {
  static std::atomic<int> counter{0};
  const fs::path dir = fs::temp_directory_path() /
                       ("sylva-map-tiles-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create the map's tile directory: " + ec.message(), dir.string());
  return dir.string();
}

}  // namespace

std::vector<std::string> tile_files(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.rfind("tile_", 0) == 0 && e.path().extension() == ".vdb") out.push_back(e.path().string());
  }
  if (ec) throw Error("cannot list the map tiles: " + ec.message(), dir);
  std::sort(out.begin(), out.end());
  return out;
}

TileStore::~TileStore() {
  if (!temporary_) return;
  std::error_code ec;
  fs::remove_all(dir_, ec);  // nothing to report from a destructor
}

std::string TileStore::path(const VoxelKey& tile) {
  if (dir_.empty()) dir_ = make_temporary_dir(), temporary_ = true;
  return (fs::path(dir_) / tile_name(tile)).string();
}

void TileStore::wrote(const VoxelKey& tile) { table_.insert(pack_key(tile), 1); }

void TileStore::move_to(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create the map's tile directory: " + ec.message(), dir);
  if (!dir_.empty() && fs::absolute(dir_) == fs::absolute(dir)) return;
  for (const std::string& f : tile_files(dir)) fs::remove(f, ec);  // an earlier run's
  if (!dir_.empty())
    for (const std::string& f : tile_files(dir_)) {
      const fs::path to = fs::path(dir) / fs::path(f).filename();
      fs::rename(f, to, ec);
      if (ec) {  // another file system: copy, then remove
        ec.clear();
        fs::copy_file(f, to, fs::copy_options::overwrite_existing, ec);
        if (ec) throw Error("cannot move a map tile: " + ec.message(), to.string());
        fs::remove(f, ec);
      }
    }
  if (temporary_) fs::remove_all(dir_, ec);
  dir_ = dir;
  temporary_ = false;
}

}  // namespace sylva::map
