#include "core/paths.h"

#include <cstdlib>

#include "core/error.h"

#ifndef COHEX_SOURCE_DIR
#define COHEX_SOURCE_DIR "."
#endif

namespace cohex {
namespace fs = std::filesystem;

fs::path source_dir() { return fs::path(COHEX_SOURCE_DIR); }

fs::path executable_dir() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

fs::path configs_dir() {
  if (const char* env = std::getenv("COHEX_CONFIGS_DIR"); env && *env) {
    if (!fs::is_directory(env)) {
      throw UserError(std::string("COHEX_CONFIGS_DIR=") + env + ": not a directory");
    }
    return fs::path(env);
  }
  const fs::path exe = executable_dir();
  if (!exe.empty() && exe.filename() == "bin") {
    const fs::path installed = exe.parent_path() / "share" / "cohex" / "configs";
    std::error_code ec;
    if (fs::is_directory(installed, ec)) return installed;
  }
  return source_dir() / "configs";
}

std::optional<fs::path> find_coexp_dir() {
  if (const char* env = std::getenv("COHEX_COEXP_DIR"); env && *env) {
    if (!fs::is_directory(env)) {
      throw UserError(std::string("COHEX_COEXP_DIR=") + env + ": not a directory");
    }
    return fs::path(env);
  }
  const fs::path candidates[] = {"data/coexp", "../shared/coexp", source_dir() / "data/coexp",
                                 source_dir() / "../shared/coexp"};
  for (const auto& c : candidates) {
    if (fs::exists(c / "RoboFail_generated.json")) return fs::weakly_canonical(c);
  }
  return std::nullopt;
}

fs::path require_coexp_dir() {
  auto dir = find_coexp_dir();
  if (!dir) {
    throw UserError(
        "the authors' coexp data was not found (looked in $COHEX_COEXP_DIR, data/coexp/, "
        "../shared/coexp/); run data/fetch.sh to download it into data/coexp/");
  }
  return *dir;
}

bool is_coexp_path(const std::string& path) { return path.rfind(kCoexpPrefix, 0) == 0; }

std::string resolve_coexp_path(const std::string& path, const std::string& where) {
  if (!is_coexp_path(path)) return path;
  const std::string rel = path.substr(std::char_traits<char>::length(kCoexpPrefix));
  try {
    return (require_coexp_dir() / rel).string();
  } catch (const UserError& e) {
    throw UserError((where.empty() ? "" : where + ": ") + path + ": " + e.what());
  }
}

}  // namespace cohex
