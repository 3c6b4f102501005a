#pragma once
// Typed experiment configs: one file per system of the paper (configs/paper/*.json) and lists of
// systems with their data and seeds (configs/paper/all.json, ablations in configs/ablations/).

#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "pipeline/modes.h"

namespace cohex::pipeline {

/// A counterfactual dataset the experiment generates with `cohex datagen` semantics, once: the
/// experiment's `generate` section into <output>/data/generated.json (systems append its pairs
/// with train_data.add_generated), a system's train_data.generate into
/// <output>/data/generated-<system>.json (that system's own).
struct GeneratedDataConfig {
  std::string config;        // generator config (configs/datagen/*.json); "" = none
  long long seed = -1;       // generator seed; -1 = the config's
  int count = 0;             // triplets; 0 = the config's
  bool allow_fewer = false;  // a count beyond what the config can make: train on what it makes
                             // (datagen --allow-fewer) instead of stopping with an error
};

/// Which pairs of the training split a system trains on (dataset ablations, Sec. V).
struct TrainDataFilter {
  TrainExclusion exclude = TrainExclusion::kNone;  // pipeline/modes.h
  // Failure families (task_id suffix after "autogen_", e.g. "dropped_e") to keep among the
  // counterfactual pairs; empty keeps all.
  std::vector<std::string> families;
  // Fraction of the (filtered) training pairs to keep, a seeded stratified sample; 1 = all.
  double fraction = 1.0;
  // Extra training pairs appended: split TSVs, or datasets in the authors' JSON schema (e.g. a
  // `cohex datagen` output), whose triplets give their two pairs each.
  std::vector<std::string> add;
  // Append the pairs of the experiment's `generate` dataset (the generated-data ablation: the
  // authors' training split plus cohex's own counterfactuals).
  bool add_generated = false;
  // Append the pairs of a dataset generated for this system alone (an ablation with one
  // generator setting per row).
  GeneratedDataConfig generate;

  bool is_identity() const {
    return exclude == TrainExclusion::kNone && families.empty() && fraction == 1.0 && add.empty() &&
           !add_generated && generate.config.empty();
  }
};

/// One system: a table row of the paper or an ablation.
struct SystemConfig {
  std::string name;          // row name in results.md (the paper's row name where it is one)
  std::string hub_id;        // Hugging Face hub id of the starting checkpoint
  std::string model;         // its folder: absolute, or relative to the experiment's models_dir
  std::string architecture;  // or an architecture config (configs/models/*.json): a model
                             // trained from scratch with the experiment's vocabulary
  SystemMode mode = SystemMode::kZeroShot;  // "mode": zero-shot, fine-tune, rules or hybrid
                                            // (pipeline/modes.h)
  std::string fallback;                     // mode hybrid: name of a model system listed before it
  bool free_text = false;        // modes rules and hybrid: the checker also reads free-text
                                 // explanations (`cohex rules --free-text`)
  std::string recipe;            // training config (configs/train/*.json) for mode fine-tune
  std::vector<std::string> set;  // --set overrides applied to the recipe
  TrainDataFilter train_data;    // which training pairs (fine-tune only)
  int max_length = 0;            // truncation length in tokens for training and evaluation;
                                 // 0 = the recipe's model.max_length (512 for zero-shot)
  std::string source;            // the file this system was read from (for messages)
};

/// Where the experiment's pairs come from.
struct ExperimentData {
  // A folder with train.csv, val.csv, test.csv ("coexp:preprocessed" = the authors' split).
  std::string split_dir;
  // Or the JSON datasets to split with `cohex split` semantics into <output>/data/.
  std::string rf;
  std::string cf;
  long long split_seed = 0;  // random_state of both train_test_split calls
  // Task types of the `unseen` subset (Table IV); unset = the split folder's run_info.json, the
  // paper's three for the authors' files or for rf/cf (data/unseen_tasks.h decides). No
  // training pair of a fine-tuned system may have one (the experiment refuses to run otherwise).
  std::optional<std::vector<std::string>> unseen_task_types;
};

/// The vocabulary of from-scratch (`architecture`) systems: a DeBERTa-v3-style SentencePiece
/// model trained once on the training split's texts plus the generated dataset's, so that every
/// such system shares one tokenizer.
struct VocabularyConfig {
  int size = 1000;  // pieces wanted (SentencePiece's soft limit)
};

/// An experiment: systems × seeds on one data split.
struct ExperimentConfig {
  std::string name;              // experiments/<name>/ unless output_dir is set
  std::string description;       // one line for results.md
  ExperimentData data;           // the split
  GeneratedDataConfig generate;  // optional generated counterfactual data
  VocabularyConfig vocabulary;   // for architecture systems
  std::vector<SystemConfig> systems;
  std::vector<long long> seeds = {0};  // training seeds (zero-shot systems run once)
  std::string models_dir = "models";   // where the hub checkpoints are expected
  std::string output_dir;              // "" = experiments/<name>
  int bootstrap_samples = 1000;        // resamples for the macro-F1 95% CI; 0 = none
};

/// Reads an experiment file. `systems` entries are file names (relative to the experiment file)
/// or inline system objects. Relative paths inside a system file are relative to that file,
/// except `coexp:` paths (the authors' data folder) and `model` (relative to models_dir).
/// Unknown keys and wrong types are UserErrors naming the file and key.
ExperimentConfig load_experiment_config(const std::string& path);

/// Parses one system object (exposed for tests); `dir` resolves relative paths.
SystemConfig parse_system_config(const Json& doc,
                                 const std::string& source,
                                 const std::string& dir);

/// Reads a `generate` object ({"config", "seed", "count"}; the config path relative to `dir`).
/// UserError naming `source` for unknown keys or a seed/count without a config.
void parse_generated_config(const Json& doc,
                            const std::string& source,
                            const std::string& dir,
                            GeneratedDataConfig* g);

/// A `generate` object as the resolved configs (run_info.json, results) record it.
Json generated_config_json(const GeneratedDataConfig& g);

/// Resolves `coexp:REL` against the authors' data folder and a relative path against `dir`.
std::string resolve_data_path(const std::string& path, const std::string& dir);

}  // namespace cohex::pipeline
