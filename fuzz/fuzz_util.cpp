#include "fuzz/fuzz_util.h"

#include <unistd.h>

#include <fstream>
#include <string_view>

#include "core/error.h"

namespace cohex::fuzz {
namespace fs = std::filesystem;

void check(bool ok, const std::string& what) {
  if (!ok) throw InvariantBroken(what);
}

std::string bytes_of(const uint8_t* data, size_t size) {
  return size ? std::string(reinterpret_cast<const char*>(data), size) : std::string();
}

namespace {

// Removed when the process ends normally (libFuzzer's -runs); fuzz_replay removes it itself
// (remove_scratch), since through the test server it ends with _exit.
struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("cohex-fuzz-" + std::to_string(::getpid()));
  Scratch() { fs::create_directories(dir); }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

void write(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error(path.string() + ": cannot write the fuzz input");
}

}  // namespace

const fs::path& scratch() {
  static const Scratch scratch;
  return scratch.dir;
}

void remove_scratch() {
  std::error_code ec;
  fs::remove_all(scratch(), ec);
}

fs::path write_input(const std::string& name, const uint8_t* data, size_t size) {
  const fs::path path = scratch() / name;
  write(path, bytes_of(data, size));
  return path;
}

fs::path write_parts(const std::vector<std::string>& names, const uint8_t* data, size_t size) {
  const fs::path& dir = scratch();
  const std::string input = bytes_of(data, size);
  const std::string_view sep = kFileSeparator;
  size_t start = 0;
  for (const std::string& name : names) {
    std::error_code ec;
    if (start > input.size()) {
      fs::remove(dir / name, ec);  // an earlier input's
      continue;
    }
    size_t end = input.find(sep, start);
    if (end == std::string::npos) end = input.size();
    write(dir / name, std::string_view(input).substr(start, end - start));
    start = end + sep.size();
  }
  return dir;
}

Tally& tally() {
  static Tally t;
  return t;
}

bool accepted(const std::string& source, const std::function<void()>& read) {
  try {
    read();
    ++tally().read;
    return true;
  } catch (const UserError& e) {
    ++tally().refused;
    const std::string message = e.what();
    check(message.find(source) != std::string::npos,
          "the UserError does not name " + source + ": " + message);
    return false;
  }
}

}  // namespace cohex::fuzz
