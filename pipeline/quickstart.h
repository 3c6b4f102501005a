#pragma once
// `cohex quickstart`: the whole toolkit on an embedded default, with no network and
// no downloaded checkpoint. Generates a counterfactual dataset with the built-in task library,
// splits it as the paper does (three task types held out as unseen), trains a SentencePiece
// vocabulary on it, builds a small DeBERTa-v3-architecture model with random weights, trains it
// with the paper's recipe (epochs and learning rate adapted to a from-scratch model) and prints
// Tables I–IV beside a majority-class baseline. When the authors' data is present, does the same
// on the paper's own split. Configured by configs/quickstart.json.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "core/labels.h"
#include "eval/report.h"

namespace cohex::pipeline {

/// configs/quickstart.json. Relative paths resolve against the file's folder.
struct QuickstartConfig {
  std::string description;                     // one line, printed and recorded
  std::string datagen;                         // generator config (configs/datagen/*.json)
  int count = 2000;                            // triplets generated at reference_minutes
  long long seed = 7;                          // generator seed
  std::vector<std::string> unseen_task_types;  // task types kept out of training (test only)
  long long split_seed = 0;                    // random_state of the paper's split
  int vocab_size = 1000;                       // SentencePiece pieces wanted (a soft limit)
  std::string architecture;                    // architecture config (configs/models/*.json);
                                               // its vocab_size is set from the vocabulary
  std::string recipe;                          // training recipe (configs/train/paper.json)
  std::vector<std::string> set;                // recipe overrides for the generated data
  std::vector<std::string> paper_set;          // recipe overrides for the paper's split
  long long train_seed = 0;                    // training seed (head, dropout, shuffling)
  double reference_minutes = 10.0;             // the budget the sizes above are chosen for
  std::string source;                          // the file it was read from
};

/// Reads a quickstart config document; `dir` resolves relative paths. Unknown keys, wrong types
/// and out-of-range values are UserErrors naming `source` and the key.
QuickstartConfig parse_quickstart_config(const Json& doc,
                                         const std::string& source,
                                         const std::string& dir);

/// Reads a quickstart config file (see parse_quickstart_config).
QuickstartConfig load_quickstart_config(const std::string& path);

/// The default config: <source tree>/configs/quickstart.json.
std::string default_quickstart_config();

/// What `cohex quickstart` was asked to do.
struct QuickstartOptions {
  std::string config;                          // config file; "" = default_quickstart_config()
  std::string out = "experiments/quickstart";  // output folder
  double minutes = 0.0;                        // time budget; 0 = the config's reference_minutes
  std::optional<int> count;            // triplets to generate (overrides the budget's scaling)
  std::optional<int> epochs;           // epochs of every training (overrides config and budget)
  bool paper_split = true;             // also run on the authors' split when it is found
  std::optional<int> max_train_pairs;  // a stratified sample of at most this many training
                                       // pairs per data set (CI-sized runs); nullopt = all
  std::string command;                 // the command line, for run_info.json
  bool force = false;                  // replace `out` even when it is not a previous quickstart
};

/// The work a budget implies: the generated triplet count scales linearly with
/// minutes / reference_minutes (at least 100), and so do the epochs on the paper's split (at
/// least 1), whose data is fixed; the generated data's epochs stay as configured. --count and
/// --epochs replace what the budget would choose.
struct QuickstartSizes {
  double scale = 1.0;    // minutes / reference_minutes
  double minutes = 0.0;  // the budget (options.minutes, or the config's reference_minutes)
  int count = 0;         // triplets to generate
  int epochs = 0;        // epochs of the generated-data training (--epochs, else the recipe's
                         // with the config's `set`)
  int paper_epochs = 0;  // epochs on the paper split (--epochs, else the recipe's with
                         // `paper_set`, × scale)
};

/// The sizes for `options` under `config` (see QuickstartSizes); reads config.recipe for its
/// epochs. UserError for a negative or absurd budget.
QuickstartSizes quickstart_sizes(const QuickstartConfig& config, const QuickstartOptions& options);

/// The first line `cohex quickstart` prints: what it will run (the triplet count, the epochs of
/// each training, the paper split only when `paper_split`) and where, naming the budget only
/// where it chose something that --count or --epochs did not fix.
std::string quickstart_plan_line(const QuickstartOptions& options,
                                 const QuickstartSizes& sizes,
                                 bool paper_split,
                                 const std::string& out);

/// One data set the quickstart trained and evaluated on.
struct QuickstartTrack {
  std::string name;                            // "generated" or "paper-split"
  std::string title;                           // heading of its tables
  std::filesystem::path dir;                   // its folder (final location)
  long long train_pairs = 0;                   // pairs in train.csv
  long long val_pairs = 0;                     // pairs in val.csv
  long long test_pairs = 0;                    // pairs in test.csv
  int vocab_pieces = 0;                        // SentencePiece pieces
  long long parameters = 0;                    // model parameters
  int epochs = 0;                              // training epochs
  double learning_rate = 0.0;                  // peak learning rate
  long long steps = 0;                         // optimiser steps
  double best_val_macro_f1 = 0.0;              // validation macro-F1 of the evaluated (best) model
  eval::EvalResult eval;                       // the model on the test split
  std::vector<std::string> unseen_task_types;  // Table IV's task types
  Coherence majority = Coherence::kN;          // the most frequent training label
  eval::EvalResult baseline;                   // always predicting `majority`, on the test split
  double seconds = 0.0;                        // wall time of the track
};

/// What a quickstart run did.
struct QuickstartResult {
  std::vector<QuickstartTrack> tracks;  // generated first, then the paper split when run
  std::string paper_split_note;         // why the paper split did not run ("" when it did)
  double seconds = 0.0;                 // wall time of the whole run
  std::string text;                     // what the command prints (also quickstart.md)
};

/// Runs the quickstart and writes `options.out` as one folder, built under a temporary name and
/// renamed when complete: generated/ (dataset.json, data/{train,val,test}.csv, vocab/ with the
/// spm.model, tokenizer files and the architecture's config.json, train/ with checkpoints,
/// best/ and final/, eval/ with report.json, report.md and the SVGs, baseline.json),
/// paper-split/ likewise when the authors' data is found, quickstart.md, quickstart.json and
/// run_info.json. An existing `out` is replaced only when it holds nothing but a previous
/// quickstart's entries; anything else is a UserError and is left untouched.
QuickstartResult run_quickstart(const QuickstartOptions& options);

/// The printed summary: per track, Tables I–IV (this run, the majority-class baseline and,
/// on the paper's split, the paper's rows), then what the numbers are and how to run the
/// paper's configuration.
std::string format_quickstart(const QuickstartResult& result, const std::string& out_dir);

}  // namespace cohex::pipeline
