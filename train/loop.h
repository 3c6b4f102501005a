#pragma once
// The one training loop of cohex, cut as Marian and Hugging Face Trainer cut theirs:
//   - an Objective (below) is what varies: the model, its data, the loss of a batch, how a
//     validation scores, how the model is saved. Sequence classification (train/trainer.cpp) and
//     masked-language-model pre-training (train/pretrain.cpp) are objectives;
//   - TrainingLoop::run drives the step — zero_grad → loss → backward → clip → AdamW → schedule,
//     one short member of the run (loop.cpp) — and its services, each a member of its own:
//     train_log.jsonl, checkpoints and bit-identical --resume, the finiteness checks,
//     SIGINT/SIGTERM, progress;
//   - TrainingScheduler (train/scheduler.h) is the policy: when to validate and checkpoint,
//     which validation is the best, when to stop.
// The tests of the loop (golden trajectory, SIGKILL resume, NaN stop) therefore cover every
// objective.

#include <torch/nn/module.h>
#include <torch/types.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "core/output_dir.h"
#include "train/distributed.h"
#include "train/options.h"
#include "train/scheduler.h"

namespace cohex::train {

/// How a run is started.
struct RunOptions {
  bool resume = false;  // continue from the newest complete checkpoint in output_dir
  std::string command;  // the command line, for run_info.json
  bool force = false;   // take an output_dir that is not a previous run's (--force)
};

/// The loss of one batch, as an objective computes it.
struct StepLoss {
  torch::Tensor loss;    // float32 scalar, with autograd
  int64_t examples = 0;  // rows in the batch (the log's examples_per_s)
  int64_t tokens = 0;    // tokens in the batch; > 0 adds tokens_per_s to the log line
  OrderedJson extra;     // further fields of the step's log line (e.g. the parts of a loss)
};

/// One validation, as an objective scores it.
struct Validation {
  double macro_f1 = 0.0;  // the score select_best "val_macro_f1" maximises
  double loss = 0.0;      // the loss select_best "val_loss" minimises
  OrderedJson metrics;    // the fields of the train_log.jsonl line after eval, step and epoch
  std::string summary;    // one phrase for the status line, e.g. "val macro-F1 0.61, loss 0.92"
};

/// What varies between trainings: the model, its data and its loss. An objective knows nothing
/// of the loop — no optimiser, schedule, log or checkpoint files.
class Objective {
 public:
  virtual ~Objective() = default;

  /// Training rows per epoch (batched train.batch_size at a time).
  virtual int64_t examples() const = 0;

  /// The module whose parameters AdamW updates (named_parameters_for_decay decides the decay),
  /// in training mode while the loop runs.
  virtual torch::nn::Module& module() = 0;

  /// The epoch's visiting order (epoch_order), rearranged if the objective wants (e.g. Hugging
  /// Face's group_by_length). Default: unchanged.
  virtual std::vector<int64_t> arrange(std::vector<int64_t> order, int64_t batch_size) const;

  /// The loss of the batch `rows` at optimiser step `step` (0-based): the forward pass in
  /// training mode, with autograd.
  virtual StepLoss loss(const std::vector<int64_t>& rows, int64_t step) = 0;

  /// Scores the validation data (eval mode, no autograd; training mode again afterwards).
  virtual Validation validate() = 0;

  /// Writes the model as a Hugging Face folder at `dir`, atomically (replacing `dir`).
  virtual void save(const std::filesystem::path& dir) = 0;
};

/// What a loop needs besides the objective.
struct LoopSettings {
  std::string command = "train";     // the command's name, in messages and the output marker
  std::filesystem::path output_dir;  // where the log, checkpoints, best/ and final/ go
  TrainOptions train;                // the optimisation and its policy
  Json resume_key;                   // the config a resumed run must share with its checkpoint
  Json config;                       // the resolved config, for run_info.json
  std::vector<std::string> inputs;   // files the run reads (never inside output_dir)
  RunOptions run;                    // resume, force, the command line
  // Data parallelism (train/distributed.h), nullptr for one process: weights
  // broadcast from rank 0, each rank a DistributedSampler shard of every epoch's order (padded
  // by repetition), gradients averaged over ranks before clipping, so that clipping, AdamW and
  // the schedule see what one process with world_size × train.batch_size rows would see; rank 0
  // alone writes the output folder, the others read its checkpoints (a shared folder, for
  // --resume on several hosts). The objectives shard validation over the ranks themselves
  // (train/evaluate.h's ScoreOptions::group, PretrainObjective::distribute).
  std::shared_ptr<ProcessGroup> group;
};

/// The part of a resolved config (to_json) that a resumed run must share with its checkpoint:
/// all but output_dir, train.threads, train.keep_checkpoints and train.dist_timeout_s (where it
/// writes, how fast, how many checkpoints it keeps, how long it waits for other ranks).
Json resume_key_of(Json config);

/// One run of the loop, writing in settings.output_dir:
///   train_log.jsonl   one line per optimiser step {"step", "epoch", "loss", "lr", "grad_norm",
///                     "examples_per_s"[, "tokens_per_s"][, "allreduce_s" when distributed][,
///                     the objective's extra fields]} (lr
///                     the rate used in the step, grad_norm before clipping) and one per
///                     validation {"eval": "val", "step", "epoch", the objective's metrics}
///   checkpoint-<step>/ at every validation (train/checkpoint.h), the newest
///                     train.keep_checkpoints kept
///   best/, final/     the objective's model folders
///   run_info.json     version, git commit, command, seed, resolved config
/// A fresh run refuses an output_dir that already holds a run unless `run.resume`; with resume,
/// training continues from the newest complete checkpoint (or starts afresh when there is none)
/// and gives the same weights bit for bit as an uninterrupted run on the same machine and thread
/// count. The resumed config must equal the checkpoint's (resume_key_of) except for
/// train.epochs and train.eval_every, which change only what is still to come. Another
/// train.epochs extends a finished or interrupted run (or shortens one not yet past the new
/// end) as Hugging Face Trainer 4.27 does for a changed num_train_epochs: the step count goes on
/// from the checkpoint's; the schedule is built afresh for the new total (epochs × batches per
/// epoch) and continues from the checkpoint's step, so step s (0-based) runs at
/// learning_rate × λ(s; new total), except the first step after the resume, which runs at the
/// rate the checkpoint's own schedule gave it (Trainer restores that rate with the optimizer's
/// param groups; for a finished linear schedule it is 0); the log up to the checkpoint is kept
/// as it was. The first steps therefore differ from a run started with the larger train.epochs,
/// whose decay spanned the larger total from step 0. A NaN or infinite loss or gradient norm throws
/// TrainingDiverged naming the step; SIGINT/SIGTERM stop after the step in progress with a
/// checkpoint of it (Interrupted).
class TrainingLoop {
 public:
  /// Checks the output folder (core/output_dir.h) and finds the checkpoint to continue from,
  /// creating nothing; sets the thread count; then seeds torch's CPU generator with train.seed,
  /// so that an objective built next draws its fresh weights from the run's seed.
  explicit TrainingLoop(LoopSettings settings);

  /// The checkpoint the run continues from (resume, and one exists): the objective loads its
  /// model from this folder. nullopt for a fresh start.
  const std::optional<std::filesystem::path>& checkpoint() const { return checkpoint_; }

  /// Trains `objective` to the end (or throws as above) and writes final/.
  void run(Objective& objective);

  /// The policy's state after run(): steps, best and last validation.
  const TrainingScheduler& scheduler() const { return *scheduler_; }

  /// Whether this process writes the run's files (one process, or rank 0 of a group).
  bool writer() const { return !settings_.group || settings_.group->rank() == 0; }

 private:
  class Run;  // one run's state and steps (loop.cpp)

  void check_output_dir_and_resume();  // rank 0's (or the only process's) part of the constructor

  LoopSettings settings_;
  OutputDirRule rule_;  // checked by the constructor, claimed by run()
  std::optional<std::filesystem::path> checkpoint_;
  std::optional<TrainingScheduler> scheduler_;
};

}  // namespace cohex::train
