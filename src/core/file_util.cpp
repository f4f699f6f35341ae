#include "sylva/core/file_util.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

#include "sylva/core/error.hpp"

namespace sylva {
namespace fs = std::filesystem;

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error("no such file", path);
  if (fs::is_directory(path, ec)) throw Error("is a directory, expected a file", path);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(std::string("cannot open file: ") + std::strerror(errno), path);
  std::string data;
  f.seekg(0, std::ios::end);
  const auto size = f.tellg();
  if (size < 0) throw Error("cannot read file", path);
  data.resize(static_cast<std::size_t>(size));
  f.seekg(0);
  f.read(data.data(), static_cast<std::streamsize>(data.size()));
  if (!f) throw Error("cannot read file", path);
  return data;
}

void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const fs::path target(path);
  std::random_device rd;
  std::string tmp_name = ".";  // built in steps: g++ 12 warns falsely (-Wrestrict) on "." + string
  tmp_name += target.filename().string();
  tmp_name += ".tmp" + std::to_string(rd() & 0xffffff);
  const fs::path tmp = target.parent_path() / tmp_name;
  try {
    {
      std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
      if (!f) throw Error(std::string("cannot create file: ") + std::strerror(errno), path);
      write(f);
      f.flush();
      if (!f) throw Error("write failed (disk full?)", path);
    }
    // fsync so the rename never publishes a file whose data is not on disk yet.
    const int fd = ::open(tmp.c_str(), O_RDONLY);
    if (fd >= 0) {
      ::fsync(fd);
      ::close(fd);
    }
    fs::rename(tmp, target);
  } catch (const fs::filesystem_error& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Error(std::string("cannot write file: ") + e.code().message(), path);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void write_file_atomic(const std::string& path, std::string_view bytes) {
  write_file_atomic(path, [&](std::ostream& os) { os.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

}  // namespace sylva
