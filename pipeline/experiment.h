#pragma once
// `cohex experiment CONFIG`: split (if needed) → train → eval for every system of an
// experiment whose checkpoint is present, over seeds, then results.md / results.json.

#include <filesystem>
#include <string>
#include <vector>

#include "core/pair_record.h"
#include "data/unseen_tasks.h"
#include "pipeline/aggregate.h"
#include "pipeline/experiment_config.h"

namespace cohex::pipeline {

/// Command-line settings that override the experiment file.
struct ExperimentRunOptions {
  std::string models_dir;        // overrides the config's models_dir ("" keeps it)
  std::vector<long long> seeds;  // overrides the config's seeds (empty keeps them)
  std::string output_dir;        // overrides experiments/<name> ("" keeps it)
  bool dry_run = false;          // only list what would run and what is skipped
  bool report_only = false;      // write results from the finished runs; train or generate nothing
  std::string command;           // the command line, for run_info.json
  bool force = false;            // write into an output folder that is not a previous experiment's
  std::string config_path;       // the experiment file (an input the output may not hold)
  bool allow_seen_unseen = false;  // score Table IV even when training data holds one of its
                                   // task types (diagnostics; refused otherwise)
  std::string init;  // --init: a model folder every checkpoint system (zero-shot, fine-tune
                     // without "architecture") starts from instead of its own ("" keeps each
                     // system's); recorded per system in results.md and results.json
  int jobs = 1;      // trainings at once, each a `cohex train` process (pipeline/train_jobs.h);
                     // 1 trains in this process, one run after another
  std::string executable;  // the cohex binary the jobs run ("" = this process's own)
  bool retrain = false;    // make again, in place, every reusable run (fine-tune training,
                           // generated data, split, from-scratch vocabulary) whose fingerprint
                           // differs from this configuration's; matching runs are still reused
  std::vector<std::string> set;  // --set KEY=VALUE applied to every fine-tuned system's training
                                 // config after the system's own "set"
};

/// The systems of `config` with --init applied: every zero-shot or fine-tune system that names a
/// checkpoint starts from `init` instead (its hub_id stays, for the record). UserError when
/// `init` holds no config.json. Returns the names of the systems it replaced.
std::vector<std::string> apply_init_override(ExperimentConfig* config, const std::string& init);

/// Keeps the training pairs `filter` selects (see TrainDataFilter); `seed` drives the
/// stratified fraction sample (numpy-compatible RandomState, as the paper split). `generated`
/// is the experiment's generated dataset (JSON), appended when filter.add_generated;
/// `system_generated` the system's own (filter.generate), appended when it is configured.
std::vector<PairRecord> filter_train_pairs(const std::vector<PairRecord>& train,
                                           const TrainDataFilter& filter,
                                           long long seed,
                                           const std::string& generated = "",
                                           const std::string& system_generated = "");

/// The experiment's `unseen` task types (Table IV): for split_dir the split's own
/// (data::resolve_unseen_task_types on its test.csv, data.unseen_task_types as the explicit
/// setting); for rf/cf, which the experiment splits itself, data.unseen_task_types or the
/// paper's three. UserError when the setting disagrees with the split folder's record.
data::UnseenTaskTypes experiment_unseen_task_types(const ExperimentConfig& config);

/// data::check_unseen_stay_unseen's check on a generator config before anything is generated:
/// UserError when it can draw a task of an unseen type (add them to its exclude_task_types).
void check_generator_keeps_unseen_out(const std::string& generator_config,
                                      const std::vector<std::string>& unseen_task_types,
                                      const std::string& where);

/// Runs the generator for `g` (its config, seed, count and allow_fewer) into `out`, as
/// `cohex datagen` would, and prints its report to stderr.
void generate_data(const GeneratedDataConfig& g, const std::string& out);

/// The fingerprint of a generated dataset (pipeline/run_fingerprint.h): the `generate` settings
/// with the generator config by content. Stored beside the dataset (generated_fingerprint_file),
/// so that the experiment, and the recipe that makes its dataset, reuse it only while it matches.
Json generated_data_fingerprint(const GeneratedDataConfig& g);

/// Where a generated dataset's fingerprint is kept: data/generated.json →
/// data/generated.fingerprint.json.
std::filesystem::path generated_fingerprint_file(const std::filesystem::path& dataset);

/// The folder a system's checkpoint is expected in: `model` if absolute or an existing
/// relative path, else models_dir/model. For an architecture system: its architecture file.
std::string system_model_dir(const SystemConfig& system, const std::string& models_dir);

/// Runs the experiment and writes <output>/results.md, results.json and run_info.json (each
/// atomically). Systems whose checkpoint folder lacks config.json are skipped, with the hub id
/// and the folder to download it to; nothing runs silently. Returns the summary.
///
/// A rerun into the same folder reuses what it made before only where the fingerprint
/// (pipeline/run_fingerprint.h) matches: each fine-tune run's (runs/<system>/seed-<k>/
/// fingerprint.json: its resolved training config, the content of its data and init, the cohex
/// version), the generated datasets' and the split's (beside them in data/) and the from-scratch
/// vocabulary's. Anything that differs, a finished or an interrupted run, is a UserError naming
/// each differing key before anything is trained, unless options.retrain.
ExperimentSummary run_experiment(const ExperimentConfig& config,
                                 const ExperimentRunOptions& options);

}  // namespace cohex::pipeline
