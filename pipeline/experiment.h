#pragma once
// `cohex experiment CONFIG`: split (if needed) → train → eval for every system of an
// experiment whose checkpoint is present, over seeds, then results.md / results.json.

#include <string>
#include <vector>

#include "core/pair_record.h"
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
};

/// Keeps the training pairs `filter` selects (see TrainDataFilter); `seed` drives the
/// stratified fraction sample (numpy-compatible RandomState, as the paper split). `generated`
/// is the experiment's generated dataset (JSON), appended when filter.add_generated;
/// `system_generated` the system's own (filter.generate), appended when it is configured.
std::vector<PairRecord> filter_train_pairs(const std::vector<PairRecord>& train,
                                           const TrainDataFilter& filter,
                                           long long seed,
                                           const std::string& generated = "",
                                           const std::string& system_generated = "");

/// Refuses (UserError naming `where`) training pairs of a task type in `unseen_task_types`:
/// the `unseen` subset (Table IV) must hold task types that no training data has seen.
void check_unseen_stay_unseen(const std::vector<PairRecord>& train,
                              const std::vector<std::string>& unseen_task_types,
                              const std::string& where);

/// The same check on a generator config before anything is generated: UserError when it can
/// draw a task of an unseen type (add them to its exclude_task_types).
void check_generator_keeps_unseen_out(const std::string& generator_config,
                                      const std::vector<std::string>& unseen_task_types,
                                      const std::string& where);

/// The folder a system's checkpoint is expected in: `model` if absolute or an existing
/// relative path, else models_dir/model. For an architecture system: its architecture file.
std::string system_model_dir(const SystemConfig& system, const std::string& models_dir);

/// Runs the experiment and writes <output>/results.md, results.json and run_info.json (each
/// atomically). Systems whose checkpoint folder lacks config.json are skipped, with the hub id
/// and the folder to download it to; nothing runs silently. Returns the summary.
ExperimentSummary run_experiment(const ExperimentConfig& config,
                                 const ExperimentRunOptions& options);

}  // namespace cohex::pipeline
