#pragma once
// The parts of an experiment's data preparation that run_experiment (pipeline/experiment.cpp)
// calls and that are not the experiment's public interface (that is pipeline/experiment.h).

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/experiment_config.h"
#include "pipeline/run_fingerprint.h"

namespace cohex::pipeline {

/// The split files a run trains, validates and tests on.
struct SplitPaths {
  std::string train, val, test;
};

/// How a rerun treats what an earlier run of the experiment left: the command that continues it
/// (for the advice) and whether --retrain was given.
struct ReuseContext {
  std::string rerun;
  bool retrain = false;
};

/// A reusable run for check_reuse, rebuilt by --retrain.
ReusableRun reusable(const std::filesystem::path& fingerprint_file,
                     bool has_state,
                     const std::string& what,
                     const ReuseContext& ctx);

/// The split: data.split_dir's files, or one made from data.rf/data.cf into <out_dir>/data/
/// (once, reused while its inputs and settings match). UserError when a file is missing.
SplitPaths prepare_split(const ExperimentConfig& config,
                         const std::vector<std::string>& unseen_task_types,
                         const std::filesystem::path& out_dir,
                         const ReuseContext& ctx);

/// A generated dataset at `path`, made once and reused while its generator settings match;
/// "" without a generator config, or with `report_only` when it is absent.
std::string prepare_generated(const GeneratedDataConfig& g,
                              const std::filesystem::path& path,
                              const ReuseContext& ctx,
                              bool report_only);

/// A from-scratch model folder for `architecture` (its config.json path), with a vocabulary
/// trained on the training split and the generated data, made once and reused while they match.
std::string prepare_scratch_model(const ExperimentConfig& config,
                                  const std::string& architecture,
                                  const std::string& train_split,
                                  const std::string& generated,
                                  const std::filesystem::path& out_dir,
                                  const ReuseContext& ctx);

}  // namespace cohex::pipeline
