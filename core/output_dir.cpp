#include "core/output_dir.h"

#include <algorithm>
#include <cstdlib>
#include <system_error>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/run_info.h"

namespace cohex {
namespace fs = std::filesystem;

namespace {

// The absolute, symlink-resolved form of `p` (as far as it exists), so that "out", "./out/" and
// a link to it compare equal.
fs::path canonical_of(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  if (ec) c = fs::absolute(p).lexically_normal();
  // weakly_canonical keeps a trailing separator ("out/"): drop it so components compare.
  return without_trailing_separator(c);
}

// True when `a` is `b` or a folder above it.
bool same_or_above(const fs::path& a, const fs::path& b) {
  auto ai = a.begin();
  auto bi = b.begin();
  for (; ai != a.end(); ++ai, ++bi) {
    if (bi == b.end() || *ai != *bi) return false;
  }
  return true;
}

// A few of the folder's entries, for a message: "a, b, c and 4 more".
std::string describe_entries(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    names.push_back(it->path().filename().string() + (it->is_directory(ec) ? "/" : ""));
  }
  std::sort(names.begin(), names.end());
  std::string out;
  const size_t shown = std::min<size_t>(names.size(), 4);
  for (size_t i = 0; i < shown; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > shown) out += " and " + std::to_string(names.size() - shown) + " more";
  return out;
}

// The first two words of a run_info.json command, "cohex eval --data …" → "eval".
std::string command_of_run_info(const fs::path& dir) {
  std::error_code ec;
  const fs::path info = dir / "run_info.json";
  if (!fs::is_regular_file(info, ec)) return "";
  try {
    Json j = Json::parse(read_file(info));
    if (!j.is_object() || !j.contains("command") || !j["command"].is_string() ||
        !j.contains("cohex_version")) {
      return "";
    }
    const std::string cmd = j["command"].get<std::string>();
    const std::string prefix = "cohex ";
    if (cmd.rfind(prefix, 0) != 0) return "";
    const size_t end = cmd.find(' ', prefix.size());
    return cmd.substr(prefix.size(), end == std::string::npos ? end : end - prefix.size());
  } catch (const std::exception&) {
    return "";
  }
}

}  // namespace

std::string output_dir_owner(const fs::path& dir) {
  std::error_code ec;
  const fs::path marker = dir / kOutputMarker;
  if (fs::is_regular_file(marker, ec)) {
    try {
      Json j = Json::parse(read_file(marker));
      if (j.is_object() && j.contains("command") && j["command"].is_string()) {
        return j["command"].get<std::string>();
      }
    } catch (const std::exception&) {
      // An unreadable marker proves nothing: treated as no marker.
    }
  }
  return command_of_run_info(dir);
}

OutputDirState check_output_dir(const fs::path& dir, const OutputDirRule& rule) {
  const std::string name = rule.flag + " " + dir.string();
  if (dir.empty()) throw UserError(rule.flag + ": an output folder is required");
  const fs::path target = canonical_of(dir);

  // Folders whose replacement would take the user's work with it: refused even with --force.
  std::error_code ec;
  const fs::path cwd = canonical_of(fs::current_path(ec));
  if (same_or_above(target, cwd)) {
    throw UserError(name +
                    ": is the working directory or a folder above it; cohex replaces its "
                    "output folder as a whole, so give a new folder, e.g. " +
                    rule.flag + " " + rule.command + "-out");
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    if (same_or_above(target, canonical_of(home))) {
      throw UserError(name + ": is the home folder or a folder above it; give a new folder");
    }
  }
  for (const std::string& input : rule.inputs) {
    if (input.empty()) continue;
    if (same_or_above(target, canonical_of(input))) {
      throw UserError(name + ": holds the input " + input +
                      ", which writing the output would destroy; give another folder");
    }
  }

  if (!fs::exists(dir, ec)) return OutputDirState::kAbsent;
  if (!fs::is_directory(dir, ec)) {
    throw UserError(name + ": exists and is a file, not a folder; give a new folder");
  }
  if (fs::is_empty(dir, ec)) return OutputDirState::kEmpty;
  const std::string owner = output_dir_owner(dir);
  if (owner == rule.command) return OutputDirState::kOurs;
  if (rule.force) return OutputDirState::kForeign;
  const std::string what = owner.empty()
                               ? "files cohex did not write (" + describe_entries(dir) + ")"
                               : "the output of `cohex " + owner + "`";
  throw UserError(name + ": exists and holds " + what +
                  "; refusing to replace it. Give a new "
                  "folder, or pass --force to replace it with this command's output");
}

void write_output_marker(const fs::path& dir, const std::string& command) {
  OrderedJson j;
  j["command"] = command;
  j["cohex_version"] = version();
  write_file_atomic(dir / kOutputMarker, j.dump() + "\n");
}

void write_output_dir(const fs::path& dir,
                      const OutputDirRule& rule,
                      const std::function<void(const fs::path& tmp)>& fill) {
  check_output_dir(dir, rule);
  write_dir_atomic(dir, [&](const fs::path& tmp) {
    fill(tmp);
    write_output_marker(tmp, rule.command);
  });
}

OutputDirState claim_output_dir(const fs::path& dir, const OutputDirRule& rule) {
  const OutputDirState state = check_output_dir(dir, rule);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) {
    throw UserError(rule.flag + " " + dir.string() + ": cannot create the folder (" + ec.message() +
                    ")");
  }
  // A --force'd folder becomes ours only if it had no owner; another command's marker stays
  // wrong either way, so it is rewritten.
  if (state != OutputDirState::kOurs) write_output_marker(dir, rule.command);
  return state;
}

void relocate_recorded_paths(const fs::path& dir, const std::string& from, const std::string& to) {
  if (from.empty() || from == to) return;
  static const std::vector<std::string> kText = {".json", ".jsonl", ".md", ".txt", ".html", ".svg"};
  // Listed first: rewriting a file creates a temporary sibling the iteration must not visit.
  std::vector<fs::path> files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string ext = it->path().extension().string();
    if (std::find(kText.begin(), kText.end(), ext) != kText.end()) files.push_back(it->path());
  }
  for (const fs::path& file : files) {
    std::string text = read_file(file);
    size_t pos = text.find(from);
    if (pos == std::string::npos) continue;
    std::string out;
    out.reserve(text.size());
    size_t last = 0;
    for (; pos != std::string::npos; pos = text.find(from, last)) {
      out.append(text, last, pos - last);
      out += to;
      last = pos + from.size();
    }
    out.append(text, last, std::string::npos);
    write_file_atomic(file, out);
  }
}

}  // namespace cohex
