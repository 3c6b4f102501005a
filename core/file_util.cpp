#include "core/file_util.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace cohex {
namespace fs = std::filesystem;

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw UserError(path.string() + ": cannot open file (" + std::strerror(errno) + ")");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw UserError(path.string() + ": read error");
  return ss.str();
}

fs::path temp_sibling(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  fs::path name = path.filename();
  return path.parent_path() / ("." + name.string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                               std::to_string(counter++));
}

namespace {

void fsync_path(const fs::path& path, int flags) {
  int fd = ::open(path.c_str(), flags);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

void write_file_atomic(const fs::path& path, const std::string& content) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  fs::path tmp = temp_sibling(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw UserError(path.string() + ": cannot write file (" + std::strerror(errno) + ")");
    }
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      fs::remove(tmp, ec);
      throw UserError(path.string() + ": write failed (disk full?)");
    }
  }
  fsync_path(tmp, O_RDONLY);
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw UserError(path.string() + ": cannot rename temporary file into place");
  }
  if (path.has_parent_path()) fsync_path(path.parent_path(), O_RDONLY | O_DIRECTORY);
}

void write_dir_atomic(const fs::path& dir, const std::function<void(const fs::path& tmp)>& fill) {
  std::error_code ec;
  if (dir.has_parent_path()) fs::create_directories(dir.parent_path(), ec);
  fs::path tmp = temp_sibling(dir);
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp);
  try {
    fill(tmp);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  // rename(2) cannot replace a non-empty folder: move the old one aside first, then drop it.
  fs::path old;
  if (fs::exists(dir)) {
    old = temp_sibling(dir);
    fs::rename(dir, old);
  }
  fs::rename(tmp, dir);
  if (!old.empty()) fs::remove_all(old, ec);
  if (dir.has_parent_path()) fsync_path(dir.parent_path(), O_RDONLY | O_DIRECTORY);
}

}  // namespace cohex
