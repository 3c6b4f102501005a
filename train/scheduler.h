#pragma once
// The training policy around the optimiser step (in the manner of Marian's Scheduler): where in
// the data the run is, when to validate and checkpoint, which validation is the best, when to
// stop. The step itself lives in loop.cpp; everything here is plain state that a checkpoint
// saves and --resume restores exactly.

#include <cstdint>
#include <string>

#include "core/json_fields.h"
#include "train/options.h"

namespace cohex::train {

/// Thrown when the loss is NaN or infinite; the message names the step (a UserError, so the CLI
/// prints it on one line and exits with status 2).
class TrainingDiverged : public UserError {
 public:
  using UserError::UserError;
};

/// The validation, checkpoint, best-selection and stopping policy of one run.
class TrainingScheduler {
 public:
  /// `examples` training rows, batched `options.batch_size` at a time for `options.epochs`.
  TrainingScheduler(const TrainOptions& options, int64_t examples);

  /// Optimiser steps of the whole run (epochs × batches per epoch).
  int64_t total_steps() const { return total_steps_; }
  /// Batches per epoch (the last one may be short).
  int64_t batches_per_epoch() const { return batches_per_epoch_; }

  /// Whether another step remains.
  bool keep_going() const { return step_ < total_steps_; }

  /// Optimiser steps done so far (the 0-based index of the next step).
  int64_t step() const { return step_; }
  /// The epoch (0-based) of the next batch.
  int64_t epoch() const { return step_ / batches_per_epoch_; }
  /// The index of the next batch within its epoch.
  int64_t batch_in_epoch() const { return step_ % batches_per_epoch_; }
  /// Epochs done as a fraction (Hugging Face's logged `epoch`): step / batches per epoch.
  double epoch_progress() const;

  /// Throws TrainingDiverged naming `what` ("loss", "gradient norm") and the step being taken
  /// when `value` is NaN or infinite.
  void check_finite(const std::string& what, double value) const;

  /// Records that one optimiser step was taken.
  void advance() { ++step_; }

  /// Whether the step just taken ends an evaluation period (end of epoch for "epoch", every N
  /// steps otherwise, and always the last step).
  bool validation_due() const;

  /// Records a validation result and returns whether it is the new best: higher macro-F1
  /// (select_best val_macro_f1), lower loss (val_loss), or every validation (last). Ties keep
  /// the earlier one, as Hugging Face's load_best_model_at_end does.
  bool record_validation(double macro_f1, double loss, const Json& metrics);

  /// Whether any validation has been recorded as best, and its step / epoch / metrics.
  bool has_best() const { return best_step_ >= 0; }
  int64_t best_step() const { return best_step_; }
  double best_epoch() const { return best_epoch_; }
  const Json& best_metrics() const { return best_metrics_; }
  /// The most recent validation's metrics (null before the first).
  const Json& last_metrics() const { return last_metrics_; }

  /// The state to save in a checkpoint.
  Json state() const;

  /// Restores state() output. UserError naming `source` when it is malformed or was made for a
  /// different number of examples or batch size. Another number of epochs is accepted (a run
  /// extended or shortened on --resume: total_steps() is this run's) as long as the saved step
  /// is not past this run's last step.
  void restore(const Json& state, const std::string& source);

  /// The optimiser steps of the run a restored state was saved by (its epochs × batches per
  /// epoch; total_steps() before any restore).
  int64_t saved_total_steps() const { return saved_total_steps_; }

 private:
  TrainOptions options_;
  int64_t examples_;
  int64_t batches_per_epoch_;
  int64_t total_steps_;
  int64_t saved_total_steps_;
  int64_t step_ = 0;
  int64_t best_step_ = -1;
  double best_epoch_ = 0.0;
  double best_value_ = 0.0;
  Json best_metrics_;
  Json last_metrics_;
};

}  // namespace cohex::train
