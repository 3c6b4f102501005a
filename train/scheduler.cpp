#include "train/scheduler.h"

#include <fmt/format.h>

#include <cmath>

#include "train/data.h"

namespace cohex::train {

TrainingScheduler::TrainingScheduler(const TrainOptions& options, int64_t examples)
    : options_(options),
      examples_(examples),
      batches_per_epoch_(
          std::max<int64_t>(1, train::batches_per_epoch(examples, options.batch_size))),
      total_steps_(batches_per_epoch_ * options.epochs),
      saved_total_steps_(total_steps_) {}

double TrainingScheduler::epoch_progress() const {
  return static_cast<double>(step_) / static_cast<double>(batches_per_epoch_);
}

void TrainingScheduler::check_finite(const std::string& what, double value) const {
  if (std::isfinite(value)) return;
  throw TrainingDiverged(fmt::format(
      "training stopped: the {} is {} at step {} (epoch {:.2f}); lower train.learning_rate or "
      "check the data",
      what, value, step_ + 1,
      static_cast<double>(step_ + 1) / static_cast<double>(batches_per_epoch_)));
}

bool TrainingScheduler::validation_due() const {
  if (step_ == 0) return false;
  if (step_ == total_steps_) return true;
  if (options_.eval_every.epoch) return step_ % batches_per_epoch_ == 0;
  return step_ % options_.eval_every.steps == 0;
}

bool TrainingScheduler::record_validation(double macro_f1, double loss, const Json& metrics) {
  last_metrics_ = metrics;
  bool better = false;
  double value = 0.0;
  switch (options_.select_best) {
    case SelectBest::kValMacroF1:
      value = macro_f1;
      better = !has_best() || value > best_value_;
      break;
    case SelectBest::kValLoss:
      value = loss;
      better = !has_best() || value < best_value_;
      break;
    case SelectBest::kLast:
      better = true;
      break;
  }
  if (better) {
    best_step_ = step_;
    best_epoch_ = epoch_progress();
    best_value_ = value;
    best_metrics_ = metrics;
  }
  return better;
}

Json TrainingScheduler::state() const {
  Json s;
  s["step"] = step_;
  s["epoch"] = epoch();
  s["batch_in_epoch"] = batch_in_epoch();
  s["examples"] = examples_;
  s["batch_size"] = options_.batch_size;
  s["epochs"] = options_.epochs;
  s["total_steps"] = total_steps_;
  s["best_step"] = best_step_;
  s["best_epoch"] = best_epoch_;
  s["best_value"] = best_value_;
  s["best_metrics"] = best_metrics_;
  s["last_metrics"] = last_metrics_;
  return s;
}

void TrainingScheduler::restore(const Json& state, const std::string& source) {
  JsonFields f(state, source + ": scheduler");
  int64_t step = 0, epoch = 0, batch = 0, examples = 0, batch_size = 0, epochs = 0, total = 0;
  f.require("step", &step);
  f.require("epoch", &epoch);
  f.require("batch_in_epoch", &batch);
  f.require("examples", &examples);
  f.require("batch_size", &batch_size);
  f.require("epochs", &epochs);
  f.require("total_steps", &total);
  f.require("best_step", &best_step_);
  f.require("best_epoch", &best_epoch_);
  f.require("best_value", &best_value_);
  f.require("best_metrics", &best_metrics_);
  f.require("last_metrics", &last_metrics_);
  f.finish();
  if (examples != examples_ || batch_size != options_.batch_size) {
    throw UserError(fmt::format(
        "{}: the checkpoint was made for {} training rows, batch size {}; this run has {}, {}",
        source, examples, batch_size, examples_, options_.batch_size));
  }
  if (step < 0 || step > total || total != epochs * batches_per_epoch_ ||
      epoch * batches_per_epoch_ + batch != step) {
    throw UserError(source + ": inconsistent data position (step, epoch, batch_in_epoch)");
  }
  if (step > total_steps_) {
    throw UserError(
        fmt::format("{}: the checkpoint is at step {} (of a {}-epoch run), past the {} steps of "
                    "train.epochs {}; resume with train.epochs at least {}",
                    source, step, epochs, total_steps_, options_.epochs,
                    (step + batches_per_epoch_ - 1) / batches_per_epoch_));
  }
  step_ = step;
  saved_total_steps_ = total;
}

}  // namespace cohex::train
