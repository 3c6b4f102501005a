#include "data/unseen_tasks.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "core/error.h"
#include "core/json_fields.h"
#include "core/sha256.h"
#include "data/pairs.h"

namespace cohex::data {

namespace fs = std::filesystem;

namespace {

// ../shared/coexp/SHA256SUMS: the authors' preprocessed/{test,train,val}.csv.
constexpr const char* kAuthorsSplitSha256[] = {
    "08faaea83d94e3caeee55879205afc04f4d743fc5b968ad5ff5abaf6ccb150a0",
    "a4408e8e2e37bdbe236fd3d8fa5dc8d02bf17fd519dc2ac3ad5da60ebc6a3d2f",
    "9f086f19d10f3f1bfbea1b322ea8fcc30f45a5e89a4e53ee3e8dd67029855b4b",
};

// The held-out task types a `cohex split` folder records, or nullopt when `dir` is none.
std::optional<std::vector<std::string>> split_folder_types(const fs::path& dir,
                                                           std::string* info_path) {
  const fs::path info = dir / "run_info.json";
  if (!fs::is_regular_file(info)) return std::nullopt;
  *info_path = info.string();
  const Json doc = read_json_file(info.string());
  static const Json::json_pointer kTypes("/config/unseen_task_types");
  if (!doc.contains(kTypes)) return std::nullopt;  // another command's folder
  const Json& types = doc.at(kTypes);
  if (!types.is_array() ||
      !std::all_of(types.begin(), types.end(), [](const Json& t) { return t.is_string(); })) {
    throw UserError(info.string() +
                    ": config.unseen_task_types must be a list of task type names, got " +
                    types.dump());
  }
  return types.get<std::vector<std::string>>();
}

std::vector<std::string> sorted_types(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

bool is_authors_split_file(const std::string& path) {
  if (!fs::is_regular_file(path)) return false;
  const std::string digest = sha256_file_hex(path);
  return std::any_of(std::begin(kAuthorsSplitSha256), std::end(kAuthorsSplitSha256),
                     [&](const char* known) { return digest == known; });
}

UnseenTaskTypes resolve_unseen_task_types(
    const std::string& test_path,
    const std::optional<std::vector<std::string>>& explicit_types,
    const std::string& setting_name) {
  UnseenTaskTypes out;
  std::string info;
  const auto recorded = split_folder_types(fs::path(test_path).parent_path(), &info);
  if (recorded) {
    if (explicit_types && sorted_types(*explicit_types) != sorted_types(*recorded)) {
      throw UserError(fmt::format(
          "{} \"{}\" disagrees with the split {} was made with ({}: \"{}\"); the held-out task "
          "types are the split's, so drop {} or make the split again with `cohex split "
          "--unseen-task-types`",
          setting_name, fmt::join(*explicit_types, ","), test_path, info, fmt::join(*recorded, ","),
          setting_name));
    }
    out.types = *recorded;
    out.source = info;
  } else if (explicit_types) {
    out.types = *explicit_types;
    out.source = setting_name;
  } else if (is_authors_split_file(test_path)) {
    out.types = kPaperUnseenTaskTypes;
    out.source = "the authors' preprocessed files (paper Sec. V)";
  } else {
    out.source = fmt::format(
        "none: {} is neither in a `cohex split` folder nor one of the authors' files; set {} "
        "to score Table IV",
        test_path, setting_name);
  }
  out.paper = sorted_types(out.types) == sorted_types(kPaperUnseenTaskTypes);
  return out;
}

void check_unseen_stay_unseen(const std::vector<PairRecord>& train,
                              const std::vector<std::string>& unseen_task_types,
                              const std::string& where,
                              const std::string& hint) {
  std::map<std::string, int> leaked;
  int total = 0;
  for (const PairRecord& p : train) {
    if (std::find(unseen_task_types.begin(), unseen_task_types.end(), p.task_type) !=
        unseen_task_types.end()) {
      ++leaked[p.task_type];
      ++total;
    }
  }
  if (leaked.empty()) return;
  std::vector<std::string> parts;
  for (const auto& [type, n] : leaked) parts.push_back(fmt::format("{} of \"{}\"", n, type));
  throw UserError(fmt::format(
      "{}: the training data holds {} pair(s) of task types that the evaluated `unseen` subset "
      "(Table IV) holds out: {}; unseen task types must never be trained on ({})",
      where, total, fmt::join(parts, ", "), hint));
}

std::string unseen_caption(const std::vector<std::string>& types) {
  if (types.empty()) return "task types unseen in training (none set for this test split)";
  return fmt::format("task types unseen in training ({})", fmt::join(types, ", "));
}

}  // namespace cohex::data
