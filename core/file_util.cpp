#include "core/file_util.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/fault_injection.h"

namespace cohex {
namespace fs = std::filesystem;

std::string read_file(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw UserError(path.string() + ": is a directory, expected a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw UserError(path.string() + ": cannot open file (" + std::strerror(errno) + ")");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw UserError(path.string() + ": read error");
  return ss.str();
}

// Without it, the temporary sibling of "explained/" would be "explained/..tmp-…", inside it.
fs::path without_trailing_separator(const fs::path& path) {
  fs::path p = path;
  while (!p.has_filename() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p;
}

std::string display_path(const fs::path& dir, const std::string& name) {
  const fs::path joined = name.empty() ? dir : dir / name;
  return without_trailing_separator(joined.lexically_normal()).string();
}

fs::path temp_sibling(const fs::path& given) {
  static std::atomic<unsigned> counter{0};
  const fs::path path = without_trailing_separator(given);
  fs::path name = path.filename();
  return path.parent_path() / ("." + name.string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                               std::to_string(counter++));
}

namespace {

// Removes temporary siblings of `path` ("." + name + ".tmp-" + pid + "-" + n, as temp_sibling
// names them) whose process no longer exists: what an interrupted run (Ctrl-C, kill) left.
// A temporary whose pid answers kill(pid, 0) (or EPERM: alive, someone else's) is kept. A run in
// another PID namespace writing the same folder would look gone; cohex assumes, as train's
// checkpoint clean-up does, that one machine writes an output folder.
void remove_dead_temporaries(const fs::path& path) {
  const std::string prefix = "." + path.filename().string() + ".tmp-";
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  std::vector<fs::path> dead;
  for (auto it = fs::directory_iterator(parent, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());  // "<pid>-<n>"
    const size_t dash = rest.find('-');
    if (dash == 0 || dash == std::string::npos || dash > 9 ||
        rest.find_first_not_of("0123456789") != dash) {
      continue;
    }
    const long pid = std::stol(rest.substr(0, dash));
    if (pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      dead.push_back(it->path());
    }
  }
  for (const auto& p : dead) fs::remove_all(p, ec);
}

// fsync(2) of `path`; returns 0 or the errno. A file that cannot be opened for it, or a file
// system that cannot sync this kind of file (EINVAL, EROFS), counts as synced: there is nothing
// more cohex could do. EIO or ENOSPC mean that written data may be lost, and are reported.
int fsync_path(const fs::path& path, int flags) {
  if (int e = injected_fault("fsync", path.string())) return e;
  int fd = ::open(path.c_str(), flags);
  if (fd < 0) return 0;
  int e = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  return e == EINVAL || e == EROFS ? 0 : e;
}

// rename(2) through the fault seam; returns 0 or the errno.
int rename_path(const fs::path& from, const fs::path& to) {
  if (int e = injected_fault("rename", to.string())) return e;
  return ::rename(from.c_str(), to.c_str()) == 0 ? 0 : errno;
}

std::string reason(int e) { return std::string(" (") + std::strerror(e) + ")"; }

// After the rename the new output is in place and complete; a failed sync of its folder means
// only that the rename may not survive a power loss. It is still an error (SQLite treats a
// failed fsync the same way): the caller must not report the output as safely written.
void sync_parent(const fs::path& path) {
  if (!path.has_parent_path()) return;
  if (int e = fsync_path(path.parent_path(), O_RDONLY | O_DIRECTORY)) {
    throw UserError(path.string() + ": written, but its folder could not be synced to disk" +
                    reason(e) + "; it may not survive a power loss");
  }
}

}  // namespace

void write_file_atomic(const fs::path& path, const std::string& content) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  fs::path tmp = temp_sibling(path);
  {
    if (int e = injected_fault("open", tmp.string())) {
      throw UserError(path.string() + ": cannot write file" + reason(e));
    }
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw UserError(path.string() + ": cannot write file" + reason(errno));
    int e = injected_fault("write", tmp.string());
    if (e == 0) {
      out.write(content.data(), static_cast<std::streamsize>(content.size()));
      out.flush();
      if (!out) e = errno != 0 ? errno : EIO;
    }
    if (e != 0) {
      out.close();
      fs::remove(tmp, ec);
      throw UserError(path.string() + ": write failed" + reason(e));
    }
  }
  if (int e = fsync_path(tmp, O_RDONLY)) {
    fs::remove(tmp, ec);
    throw UserError(path.string() + ": cannot sync the written file to disk" + reason(e));
  }
  if (int e = rename_path(tmp, path)) {
    fs::remove(tmp, ec);
    throw UserError(path.string() + ": cannot rename temporary file into place" + reason(e));
  }
  sync_parent(path);
}

void write_dir_atomic(const fs::path& given, const std::function<void(const fs::path& tmp)>& fill) {
  const fs::path dir = without_trailing_separator(given);
  std::error_code ec;
  if (dir.has_parent_path()) fs::create_directories(dir.parent_path(), ec);
  remove_dead_temporaries(dir);
  fs::path tmp = temp_sibling(dir);
  fs::remove_all(tmp, ec);
  int e = injected_fault("mkdir", tmp.string());
  if (e == 0 && !fs::create_directories(tmp, ec)) e = ec ? ec.value() : EEXIST;
  if (e != 0) throw UserError(dir.string() + ": cannot create a folder beside it" + reason(e));
  try {
    fill(tmp);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  // rename(2) cannot replace a non-empty folder: move the old one aside first, then drop it.
  // Whatever fails, `dir` ends as it was (the old folder) or as the new one, never missing.
  fs::path old;
  if (fs::exists(dir)) {
    old = temp_sibling(dir);
    if ((e = rename_path(dir, old))) {
      fs::remove_all(tmp, ec);
      throw UserError(dir.string() + ": cannot move the previous folder aside" + reason(e));
    }
  }
  if ((e = rename_path(tmp, dir))) {
    const int back = old.empty() ? 0 : rename_path(old, dir);
    fs::remove_all(tmp, ec);
    std::string message = dir.string() + ": cannot rename the new folder into place" + reason(e);
    if (back != 0) {
      message += "; the previous folder could not be put back" + reason(back) + " and is at " +
                 old.string();
    }
    throw UserError(message);
  }
  if (!old.empty()) fs::remove_all(old, ec);
  sync_parent(dir);
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    start = end + 1;
  }
  return lines;
}

}  // namespace cohex
