#include "pipeline/run_fingerprint.h"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "core/run_info.h"
#include "core/sha256.h"
#include "train/options.h"

namespace cohex::pipeline {
namespace fs = std::filesystem;

namespace {

// What does not change a run's numbers (as train::resume_key_of): where it writes, its thread
// count, how many checkpoints it keeps, how long distributed ranks wait.
const std::vector<std::string> kNotInFingerprint = {
    "output_dir", "train.threads", "train.keep_checkpoints", "train.dist_timeout_s"};

bool hidden(const fs::path& p) {
  const std::string name = p.filename().string();
  return !name.empty() && name[0] == '.';
}

// A JSON file by its parsed content (keys sorted), so that a model saved again with its config's
// keys in another order is the same model; any other file by its bytes.
std::string file_content_hash(const fs::path& file) {
  if (file.extension() == ".json") {
    const Json doc = Json::parse(read_file(file), nullptr, /*allow_exceptions=*/false);
    if (!doc.is_discarded()) return sha256_hex(doc.dump());
  }
  return sha256_file_hex(file.string());
}

std::string folder_hash(const fs::path& dir) {
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
       ++it) {
    if (hidden(it->path())) {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file()) files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  std::string listing;
  for (const fs::path& f : files) {
    const std::uintmax_t size = fs::file_size(f);
    listing += fs::relative(f, dir).generic_string() + "\t" +
               (size <= kContentHashLimit ? file_content_hash(f) : fmt::format("{} bytes", size)) +
               "\n";
  }
  return "sha256:" + sha256_hex(listing);
}

void flatten_into(const Json& value, const std::string& prefix, Json* out) {
  if (value.is_object() && !value.empty()) {
    for (auto it = value.begin(); it != value.end(); ++it) {
      flatten_into(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    }
    return;
  }
  (*out)[prefix] = value;
}

// A value as a message shows it: strings unquoted, content hashes shortened.
std::string shown(const Json& fingerprint, const std::string& key) {
  if (!fingerprint.is_object() || !fingerprint.contains(key)) return "(none)";
  const Json& v = fingerprint.at(key);
  if (!v.is_string()) return v.dump();
  const std::string s = v.get<std::string>();
  return s.rfind("sha256:", 0) == 0 && s.size() > 19 ? s.substr(0, 19) + "…" : s;
}

}  // namespace

std::string content_hash(const std::string& path) {
  if (path.empty()) return "";
  const fs::path p(path);
  if (fs::is_directory(p)) return folder_hash(p);
  if (!fs::is_regular_file(p))
    throw UserError(path + ": not found (needed for a run's fingerprint)");
  // An architecture's config.json as a model init: its folder holds the tokenizer too.
  if (p.filename() == "config.json") return folder_hash(p.parent_path());
  return "sha256:" + sha256_file_hex(path);
}

Json fingerprint_of(const Json& config,
                    const std::vector<std::string>& paths,
                    const std::vector<std::string>& drop,
                    const std::map<std::string, std::string>& known) {
  Json flat = Json::object();
  flatten_into(config, "", &flat);
  for (const std::string& key : drop) flat.erase(key);
  const auto hash_of = [&](const std::string& path) {
    const auto it = known.find(path);
    return it != known.end() ? it->second : content_hash(path);
  };
  for (const std::string& key : paths) {
    if (!flat.contains(key)) continue;
    Json& v = flat[key];
    if (v.is_string()) {
      v = hash_of(v.get<std::string>());
    } else if (v.is_array()) {
      for (Json& e : v) {
        if (e.is_string()) e = hash_of(e.get<std::string>());
      }
    }
  }
  flat["cohex_version"] = version();
  return flat;
}

Json training_fingerprint(const Json& resolved, const std::map<std::string, std::string>& known) {
  return fingerprint_of(resolved,
                        {"model.init", "model.tokenizer", "data.train", "data.val", "data.test"},
                        kNotInFingerprint, known);
}

Json pretraining_fingerprint(const Json& resolved) {
  return fingerprint_of(resolved,
                        {"model.init", "model.tokenizer", "corpus.files", "corpus.val_files"},
                        kNotInFingerprint);
}

Json planned_training_fingerprint(const std::string& config_path,
                                  const std::vector<std::string>& overrides,
                                  const std::map<std::string, std::string>& known) {
  Json doc = read_json_file(config_path);
  for (const std::string& o : overrides) apply_override(&doc, o);
  return training_fingerprint(train::to_json(train::parse_train_config(doc, config_path)), known);
}

std::string fingerprint_id(const Json& fingerprint) {
  return sha256_hex(fingerprint.dump()).substr(0, 12);
}

std::vector<std::string> fingerprint_differences(const Json& before, const Json& now) {
  std::set<std::string> keys;
  for (const Json* j : {&before, &now}) {
    if (!j->is_object()) continue;
    for (auto it = j->begin(); it != j->end(); ++it) keys.insert(it.key());
  }
  std::vector<std::string> out;
  for (const std::string& k : keys) {
    const bool in_before = before.is_object() && before.contains(k);
    const bool in_now = now.is_object() && now.contains(k);
    if (in_before && in_now && before.at(k) == now.at(k)) continue;
    out.push_back(fmt::format("{}: {} → {}", k, shown(before, k), shown(now, k)));
  }
  return out;
}

Json read_fingerprint(const fs::path& file) {
  if (!fs::is_regular_file(file)) return Json();
  return parse_json(read_file(file), file.string());
}

void write_fingerprint(const fs::path& file, const Json& fingerprint) {
  write_file_atomic(file, fingerprint.dump(2) + "\n");
}

Reuse check_reuse(const ReusableRun& run, const Json& fingerprint, bool retrain) {
  if (!run.has_state) return Reuse::kFresh;
  const Json before = read_fingerprint(run.fingerprint_file);
  std::vector<std::string> differences;
  if (before.is_null()) {
    differences.push_back("no fingerprint recorded (" + run.fingerprint_file.string() +
                          " is missing: a run from before fingerprints, or not a cohex run)");
  } else {
    differences = fingerprint_differences(before, fingerprint);
    if (differences.empty()) return Reuse::kReuse;
  }
  if (retrain) {
    status("{}: {}; made again ({})\n", run.what, fmt::join(differences, "; "), run.option);
    return Reuse::kRebuild;
  }
  throw UserError(fmt::format(
      "{}: was made with another configuration than this one, so it is not reused:\n  {}\n"
      "Either pass {} to make it again in place (`{} {}`; the runs that match are still "
      "reused), or give another --out to keep it",
      run.what, fmt::join(differences, "\n  "), run.option, run.rerun, run.option));
}

}  // namespace cohex::pipeline
