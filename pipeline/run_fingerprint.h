#pragma once
// Fingerprints of reusable runs: what determines a run's result (its resolved settings, the
// content of the files it reads, the cohex version), so that a rerun into the same folder
// reuses a run only when it would make the same thing, and otherwise says what changed.
//
// A fingerprint is a flat JSON object with dotted keys ("train.learning_rate", "data.train")
// serialised with sorted keys. Files and model folders are recorded by content ("sha256:<hex>"),
// never by path or mtime, so that the same run under another --out has the same fingerprint.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/json_fields.h"

namespace cohex::pipeline {

/// Files up to this size are hashed by content inside a model folder; larger ones (pre-trained
/// weights of hundreds of megabytes) by name and size.
constexpr std::uintmax_t kContentHashLimit = 256ull << 20;

/// "sha256:<hex>" of a file's bytes, or of a folder's: every file below it except hidden ones,
/// in sorted order, each by relative name and content (by size above kContentHashLimit). A model
/// init that is a file (an architecture's config.json) is hashed as its folder, which holds its
/// tokenizer. "" for an empty path; UserError naming the path when it does not exist.
std::string content_hash(const std::string& path);

/// `config` flattened into dotted keys (arrays stay values). Keys in `paths` (dotted, e.g.
/// "data.train") name files or folders: their values become content hashes (a string array
/// element by element), `known` giving the hash of a path whose file is yet to be written.
/// Keys in `drop` are left out (output folders, thread counts).
Json fingerprint_of(const Json& config,
                    const std::vector<std::string>& paths,
                    const std::vector<std::string>& drop,
                    const std::map<std::string, std::string>& known = {});

/// A training run's fingerprint: the resolved training config (train::to_json as
/// train::resume_key_of keeps it: no output_dir, no thread count) with model.init,
/// model.tokenizer and the data files by content, plus "cohex_version".
Json training_fingerprint(const Json& resolved_train_config,
                          const std::map<std::string, std::string>& known = {});

/// training_fingerprint of the training `config_path` will run with `overrides` applied (as
/// train::load_train_config reads it, unknown keys and bad values being UserErrors), without
/// needing the files it names to exist yet: `known` gives their content hashes.
Json planned_training_fingerprint(const std::string& config_path,
                                  const std::vector<std::string>& overrides,
                                  const std::map<std::string, std::string>& known = {});

/// The keys a pre-training's fingerprint leaves out or records by content (train::to_json of a
/// PretrainConfig), as training_fingerprint does for a training.
Json pretraining_fingerprint(const Json& resolved_pretrain_config);

/// The first 12 hex digits of the SHA-256 of the fingerprint's serialisation (results.md).
std::string fingerprint_id(const Json& fingerprint);

/// "key: old → new" for every key whose value differs (absent keys read "(none)"), in key order.
std::vector<std::string> fingerprint_differences(const Json& before, const Json& now);

/// What to do with a reusable run.
enum class Reuse {
  kFresh,    // nothing there yet: make it (and record the fingerprint first)
  kReuse,    // it matches: reuse it, or resume it when it was interrupted
  kRebuild,  // it differs and --retrain was given: remove it and make it again
};

/// A reusable run: where its fingerprint is stored, whether the run left anything (finished or
/// interrupted), and names for messages.
struct ReusableRun {
  std::filesystem::path fingerprint_file;
  bool has_state = false;
  std::string what;    // e.g. "ours seed 0 (runs/ours/seed-0)"
  std::string rerun;   // the command that made it, for the advice ("cohex experiment X.json")
  std::string option;  // the flag that rebuilds it: "--retrain"
};

/// Compares `fingerprint` with the stored one. A run with state whose fingerprint differs, or
/// that has none recorded, is kRebuild with `retrain` and otherwise a UserError naming every
/// differing key (old → new) and the two ways forward (--retrain, or another --out).
Reuse check_reuse(const ReusableRun& run, const Json& fingerprint, bool retrain);

/// Writes the fingerprint file atomically (sorted keys, two-space indent).
void write_fingerprint(const std::filesystem::path& file, const Json& fingerprint);

/// The stored fingerprint, or null when there is none.
Json read_fingerprint(const std::filesystem::path& file);

}  // namespace cohex::pipeline
