#pragma once
// `cohex recipe CONFIG`: the offline recipe in one command — generated data →
// vocabulary → pre-training → coherence stage → the paper's fine-tuning over seeds → Tables I–IV
// (with the novel / source / family subsets and the paper's rows beside, via `cohex
// experiment`'s results writer). Each stage writes its own folder under output_dir and is
// skipped when its output is complete and its fingerprint (<stage>/fingerprint.json: its settings
// and its inputs by content, pipeline/run_fingerprint.h) matches; a stage whose fingerprint
// differs is refused unless --retrain makes it again. The training stages continue from their
// newest checkpoint when stopped, so an interrupted recipe run again picks up where it stopped.
//
//   output_dir/nli/                   with "nli_corpora": their pairs (pairs.jsonl) and texts
//                                     (text.jsonl) (stage "nli")
//   output_dir/finetune/data/generated.json   the generator's pairs (stage "data")
//   output_dir/vocab/                 `cohex vocab` + the architecture's config.json
//   output_dir/pretrain/              `cohex pretrain` (final/ is the encoder)
//   output_dir/coherence/             `cohex train` on the generated pairs (best/); with
//                                     "nli_corpora" on those and the corpora's
//                                     (coherence-data/train.jsonl beside it)
//   output_dir/finetune/              `cohex experiment` (results.md, results.json, runs/)
//   output_dir/timings.json           wall seconds of every stage (a skipped stage keeps the
//                                     time measured when it ran)

#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "pipeline/aggregate.h"
#include "pipeline/experiment_config.h"

namespace cohex::pipeline {

/// configs/offline/*.json recipe files. Relative paths are relative to the file.
struct RecipeConfig {
  std::string name;                              // experiments/<name>/ unless output_dir is set
  std::string description;                       // one line for results.md
  std::string split_dir = "coexp:preprocessed";  // train.csv, val.csv, test.csv
  GeneratedDataConfig generate;                  // the generated pairs (corpus and coherence data)
  int vocab_size = 1000;                         // SentencePiece pieces wanted
  std::string architecture;                      // architecture config of the encoder
  std::string pretrain;                          // pretrain config; "" = no pre-training stage
  std::string coherence;                         // train config of the coherence stage; "" = none
  std::string finetune;                          // train config of the paper's fine-tuning
  std::vector<std::string> coherence_set;        // --set overrides of the coherence config
                                                 // (e.g. "train.threads=1")
  std::vector<std::string> finetune_set;         // --set overrides of that config
  // NLI corpora in JSON Lines (MNLI, SNLI, ANLI; core/nli_corpus.h), relative to the file: their
  // texts join the vocabulary's and pre-training's corpus, their pairs the coherence stage's.
  // cohex ships and downloads none; a lab that has one names it here. [] = none.
  std::vector<std::string> nli_corpora;
  long long nli_max_pairs = 0;  // keep this many of their pairs (a seeded sample, file order
                                // kept), for the 2-hour budget; 0 = all
  int max_length = 256;         // training and evaluation truncation
  std::vector<long long> seeds = {0, 1, 2};  // fine-tuning seeds
  int jobs = 1;  // fine-tuning seeds trained at once, each a `cohex train` process (same weights
                 // as one after another: pipeline/train_jobs.h)
  // Table IV's task types, kept out of every stage's data; unset = the split folder's record
  // (data::resolve_unseen_task_types: run_info.json, or the paper's three for the authors').
  std::optional<std::vector<std::string>> unseen_task_types;
  int bootstrap_samples = 1000;   // macro-F1 CI resamples
  bool hybrid_row = false;        // also report "Offline recipe + rules": the rule checker's label
                                  // where it reads a test pair, the recipe's model elsewhere
  bool hybrid_free_text = false;  // also report "Offline recipe + rules (free text)": the same
                                  // with the checker's free-text reader (`--rules-free-text`)
  std::string output_dir;         // "" = experiments/<name>
  std::string source;             // the file it was read from
};

/// Reads a recipe file: unknown keys, wrong types and missing stage files are UserErrors naming
/// the file and the key.
RecipeConfig load_recipe_config(const std::string& path);

/// Command-line settings over the file.
struct RecipeRunOptions {
  std::string init;              // fine-tune from this model folder: the stages before are not run
  std::string split_dir;         // another split folder ("" keeps the file's)
  std::vector<long long> seeds;  // other seeds (empty keeps the file's)
  std::string output_dir;        // another output folder ("" keeps the file's)
  std::string command;           // the command line, for run_info.json
  bool force = false;            // take an output folder that is not a previous recipe's
  int jobs = 0;                  // fine-tuning seeds trained at once (0 keeps the file's)
  std::string until;             // stop after this stage ("data", "vocab", "pretrain",
                                 // "coherence"): no fine-tuning, the test split is not scored
                                 // (a selection round that needs only a stage's output); "" =
                                 // every stage
  bool retrain = false;          // make again, in place, every stage and fine-tuning run whose
                                 // fingerprint differs (matching ones are still reused)
};

/// `cohex recipe --dry-run`: resolves and checks everything the run reads (the recipe and its
/// stage configs, the split files, Table IV's task types against the generator config, the
/// --init folder, the output-folder rule) and returns the stages it would run, and which are
/// done. Writes nothing; the same UserErrors as the run.
std::string plan_recipe(const RecipeConfig& config, const RecipeRunOptions& options);

/// Runs the recipe (see the top of this file) and returns the fine-tuning experiment's summary;
/// with options.until, the stages up to that one only, and an empty summary.
ExperimentSummary run_recipe(const RecipeConfig& config, const RecipeRunOptions& options);

}  // namespace cohex::pipeline
