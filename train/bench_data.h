#pragma once
// `cohex bench --data/--infer-data`: real epochs and real inference passes over split
// files, tokenisation included, under the authors' padding policy and under cohex's.

#include <string>
#include <vector>

#include "core/json_fields.h"
#include "train/bench.h"

namespace cohex::train {

/// The padding policies of a training epoch. Every policy visits the rows in the same seeded
/// shuffled order (epoch_order, seed 0) in batches of BenchOptions::batch.
///   global: every batch padded to the dataset's longest pair, as the authors' script did (the
///           longest of every file given, --data and --infer-data, or --global-length);
///   batch:  each batch padded to its own longest (cohex train's default);
///   bucket: the order grouped by length as Hugging Face's group_by_length does
///           (train/data.h group_by_length), then batched and padded per batch.
std::vector<std::string> data_bench_paddings();

/// What `--data`/`--infer-data` time, beyond BenchOptions (architecture, batch, threads, bf16).
struct DataBenchOptions {
  std::string train;      // split TSV to train epochs on ("" = no training timing)
  std::string infer;      // split TSV to run inference over ("" = no inference timing)
  std::string tokenizer;  // Hugging Face folder with the tokenizer files (required)
  std::vector<std::string> paddings = data_bench_paddings();  // policies to time, in order
  int epochs = 1;                                             // epochs per policy
  int infer_batch = 32;   // pairs per forward pass of batched inference
  int max_length = 512;   // longest_first truncation of each pair (special tokens included)
  int global_length = 0;  // tokens of global padding; 0 = the longest pair of all files given
};

/// One training policy's measurements.
struct EpochTiming {
  std::string padding;          // global, batch or bucket
  double seconds = 0.0;         // tokenising the file + all epochs' optimiser steps
  double tokenize_s = 0.0;      // of which reading and tokenising the file
  long long steps = 0;          // optimiser steps
  long long padded_tokens = 0;  // tokens the model processed, padding included
};

/// One inference policy's measurements.
struct InferTiming {
  std::string policy;      // one-at-a-time-global (the authors'), one-at-a-time, batched
  double seconds = 0.0;    // tokenising + every forward pass
  long long forwards = 0;  // forward passes
  long long padded_tokens = 0;
};

/// A split file and the token lengths of its pairs under the benchmark's tokenizer.
struct SplitLengths {
  std::string file;
  long long rows = 0;
  long long longest = 0;     // tokens of the longest pair
  double mean_length = 0.0;  // mean tokens per pair

  /// {"file", "rows", "longest", "mean_length"}.
  OrderedJson to_json() const;
};

struct DataBenchResult {
  BenchResult setup;  // arch, batch, threads, bf16, peak_rss_mb, openblas_coretype, ... (no times)
  long long global_length = 0;  // tokens every pair is padded to under global padding
  SplitLengths train;           // the --data file (empty file name without one)
  std::vector<EpochTiming> epochs;
  SplitLengths test;  // the --infer-data file (empty file name without one)
  std::vector<InferTiming> infer;

  OrderedJson to_json() const;
};

/// Runs the data benchmark: for each padding policy a fresh model with the same random weights
/// (seed 0) trains `epochs` epochs (forward, label-smoothed loss, backward, clipping, AdamW, as
/// run_bench's step); then inference over the infer file one pair at a time padded to the
/// dataset's longest, one at a time unpadded, and batched (model::predict). UserError on bad
/// options or files.
DataBenchResult run_data_bench(const BenchOptions& bench, const DataBenchOptions& options);

/// A human-readable summary with the speed-ups against the authors' policies.
std::string format_data_bench(const DataBenchResult& result);

}  // namespace cohex::train
