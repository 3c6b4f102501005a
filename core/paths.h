#pragma once
// Where cohex finds the authors' data (never shipped in the repository: it has no license).

#include <filesystem>
#include <optional>
#include <string>

namespace cohex {

/// The folder holding the authors' coexp data (RoboFail_generated.json, ...,
/// preprocessed/{train,val,test}.csv), searched in this order: $COHEX_COEXP_DIR, then
/// `data/coexp/` and `../shared/coexp/` relative to the working directory, then the same two
/// relative to the source tree the binary was built from. nullopt when none exists; a set but
/// missing $COHEX_COEXP_DIR is an error (UserError), not a silent fallback.
std::optional<std::filesystem::path> find_coexp_dir();

/// Like find_coexp_dir() but throws a UserError that says how to get the data.
std::filesystem::path require_coexp_dir();

/// The prefix by which configs name a file inside the authors' data folder, e.g.
/// "coexp:preprocessed/train.csv".
inline constexpr const char kCoexpPrefix[] = "coexp:";

/// Whether `path` starts with kCoexpPrefix.
bool is_coexp_path(const std::string& path);

/// A kCoexpPrefix path as the file inside require_coexp_dir(); any other path unchanged. When the
/// folder is missing the UserError starts with "`where`: `path`: " (just "`path`: " when `where`
/// is empty), so a config error names the file and key that asked for it.
std::string resolve_coexp_path(const std::string& path, const std::string& where = "");

/// The source tree cohex was built from (for locating configs/ when run from elsewhere).
std::filesystem::path source_dir();

/// The folder of cohex's own configs (quickstart.json, datagen/, tasks/, models/, train/), in
/// this order: $COHEX_CONFIGS_DIR; `<prefix>/share/cohex/configs` when the running binary is
/// `<prefix>/bin/cohex` (cmake --install, the .deb), so an installed cohex never reads the tree
/// it was built from; else the source tree's configs/ (a build folder).
std::filesystem::path configs_dir();

/// The folder holding the running executable (from /proc/self/exe; empty if unknown).
std::filesystem::path executable_dir();

}  // namespace cohex
