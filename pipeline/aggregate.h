#pragma once
// Results over systems and seeds: mean ± std per table cell, bootstrap confidence intervals for
// macro-F1, and results.md / results.json with the paper's numbers beside ours.

#include <string>
#include <vector>

#include "core/json_fields.h"
#include "core/labels.h"
#include "core/pair_record.h"
#include "data/unseen_tasks.h"
#include "eval/report.h"
#include "pipeline/modes.h"

namespace cohex::pipeline {

/// One evaluated run (a system at one seed).
struct RunResult {
  long long seed = 0;                  // training seed (0 for zero-shot runs)
  eval::EvalResult eval;               // metrics on the test split
  std::vector<Coherence> predictions;  // per test pair, in file order (for the bootstrap)
  std::string dir;                     // the run's folder
  double train_s = -1;                 // wall seconds of its training (<dir>/timing.json, by the
                                       // run that trained it); -1 = not known
  Json fingerprint;                    // what determined its training (pipeline/run_fingerprint.h:
                                       // <dir>/fingerprint.json); null for runs that train nothing
};

/// One system of the experiment: its runs, or why it was skipped.
struct SystemResult {
  std::string name;                         // row name
  SystemMode mode = SystemMode::kZeroShot;  // its config's mode
  std::string hub_id;                       // the checkpoint it starts from
  std::string init;         // the model folder `--init` started it from instead ("" = its own)
  bool skipped = false;     // true when it could not run
  std::string skip_reason;  // why, and what to download where
  std::vector<RunResult> runs;
  std::vector<std::string> notes;  // lines results.md lists under "Notes" (e.g. rule coverage)
};

/// Mean and sample standard deviation (n − 1; 0 for a single value).
struct MeanStd {
  double mean = 0.0;
  double std = 0.0;
};

MeanStd mean_std(const std::vector<double>& values);

/// 95% percentile-bootstrap interval of the macro-F1 over `gold`: `samples` resamples of the
/// examples with replacement (std::mt19937_64 seeded with `seed`; indices drawn as
/// `engine() % n`), each scored as the mean over runs of that run's macro-F1 on the resample.
/// Returns {low, high} (the 2.5th and 97.5th percentiles), or {nan, nan} when samples is 0.
std::pair<double, double> bootstrap_macro_f1(const std::vector<Coherence>& gold,
                                             const std::vector<std::vector<Coherence>>& runs,
                                             int samples,
                                             unsigned long long seed = 0);

/// Paired 95% percentile-bootstrap interval of macro-F1(b) − macro-F1(a) over the examples
/// where `keep` is true (all when empty): both systems scored on the same resamples (as
/// bootstrap_macro_f1 draws them), each as the mean over its runs. {nan, nan} when samples is
/// 0 or either has no run.
std::pair<double, double> bootstrap_macro_f1_difference(
    const std::vector<Coherence>& gold,
    const std::vector<std::vector<Coherence>>& a,
    const std::vector<std::vector<Coherence>>& b,
    const std::vector<bool>& keep,
    int samples,
    unsigned long long seed = 0);

/// Everything results.md and results.json report.
struct ExperimentSummary {
  std::string name;
  std::string description;
  std::string test_source;       // the test split file
  bool paper_split = false;      // test_source is the paper's test split (is_paper_test_split)
  std::vector<PairRecord> test;  // its pairs (gold labels for the bootstrap)
  std::vector<SystemResult> systems;
  int bootstrap_samples = 1000;
  Json config = Json::object();  // the resolved experiment config
  data::UnseenTaskTypes unseen;  // Table IV's task types and where they came from
};

/// results.json: per system, per subset, per class F1 and macro-F1 as mean/std over seeds, the
/// per-seed values, the macro-F1 CI, skipped systems with reasons, the config and git commit.
OrderedJson results_json(const ExperimentSummary& summary);

/// results.md: one table per paper table (and the triplet level) with every system's
/// "mean ± std" cells, the paper's published rows beside them when `paper_split` (otherwise one
/// line says why they are absent), a sentence instead of the table of a subset without pairs,
/// the CIs, the skipped systems with what to download where, the configuration and the cohex
/// version.
std::string results_markdown(const ExperimentSummary& summary);

}  // namespace cohex::pipeline
