#include "train/pretrain.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <cmath>
#include <memory>
#include <optional>

#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "model/autocast.h"
#include "model/deberta_v2_mlm.h"
#include "model/weights.h"
#include "train/pretrain_data.h"
#include "train/rtd.h"

namespace cohex::train {
namespace fs = std::filesystem;

namespace {

/// Masked language modelling (BERT; Hugging Face's DebertaV2ForMaskedLM loss): cross entropy of
/// the MLM head's logits on the chosen tokens only.
class MaskedLmObjective : public PretrainObjective {
 public:
  MaskedLmObjective(const PretrainConfig& config, const std::optional<fs::path>& checkpoint)
      : PretrainObjective(config.train.group_by_length), bf16_(config.train.bf16) {
    PretrainInit init = resolve_pretrain_init(config, checkpoint);
    model_ = model::make_deberta_v2_mlm(init.architecture, init.config_file.string());
    if (!init.folder.empty()) {
      model::LoadReport report = model::load_masked_lm_weights(
          *model_, model::read_model_weights(init.folder), init.folder.string());
      if (!checkpoint) model::log_load_report(report, init.folder.string());
    }
    load_data(config, init, checkpoint.has_value(), model_->config(),
              fmt::format("a fresh {}-layer DeBERTa-v2 MLM of width {} ({} parameters)",
                          model_->config().num_hidden_layers, model_->config().hidden_size,
                          parameter_count(*model_)));
  }

  torch::nn::Module& module() override { return *model_; }

  StepLoss loss(const std::vector<int64_t>& rows, int64_t step) override {
    MaskedBatch b = data_->training_batch(rows, step);
    StepLoss out;
    out.loss = masked_loss(b, /*sum=*/false).loss;
    out.examples = static_cast<int64_t>(rows.size());
    out.tokens = b.inputs.attention_mask.sum().item<int64_t>();
    return out;
  }

  Validation validate() override {
    torch::NoGradGuard no_grad;
    const bool was_training = model_->is_training();
    model_->eval();
    // Per batch: the summed loss, the right predictions, the masked tokens.
    const std::vector<double> t = validation_totals(3, [&](size_t i) {
      MlmScore s = masked_loss(data_->validation()[i], /*sum=*/true);
      return std::vector<double>{s.loss.item<double>(), static_cast<double>(s.correct),
                                 static_cast<double>(s.count)};
    });
    const double loss_sum = t[0];
    const auto correct = static_cast<int64_t>(t[1]), count = static_cast<int64_t>(t[2]);
    if (was_training) model_->train();
    Validation v;
    v.loss = count > 0 ? loss_sum / static_cast<double>(count) : 0.0;
    const double accuracy = count > 0 ? static_cast<double>(correct) / count : 0.0;
    v.macro_f1 = accuracy;  // select_best is val_loss or last in pre-training
    v.metrics["loss"] = v.loss;
    v.metrics["accuracy"] = accuracy;
    v.metrics["perplexity"] = std::exp(std::min(v.loss, 50.0));
    v.metrics["masked_tokens"] = count;
    v.summary = fmt::format("val MLM loss {:.4f}, accuracy {:.4f}", v.loss, accuracy);
    return v;
  }

  void save(const fs::path& dir) override {
    model::save_masked_lm(*model_, data_->tokenizer(), dir);
  }

 private:
  MlmScore masked_loss(const MaskedBatch& b, bool sum) {
    model::Batch in = b.inputs;
    in.input_ids = b.masked.input_ids;
    const torch::Tensor chosen = b.masked.labels.ne(-100);  // [batch, seq]
    torch::Tensor hidden;
    {
      model::Bf16Autocast autocast(bf16_);
      hidden = model_->encode(in).index({chosen});  // [chosen, hidden]
    }
    return mlm_score(*model_, hidden, b.masked.labels.index({chosen}), bf16_, sum);
  }

  bool bf16_;
  model::DebertaV2ForMaskedLM model_{nullptr};
};

}  // namespace

PretrainResult run_pretraining(const PretrainConfig& config, const RunOptions& run) {
  const fs::path out(config.output_dir);
  LoopSettings settings;
  settings.command = "pretrain";
  settings.output_dir = out;
  settings.train = config.train;
  settings.resume_key = resume_key_of(to_json(config));
  settings.config = to_json(config);
  settings.inputs = config.corpus.files;
  settings.inputs.insert(settings.inputs.end(), config.corpus.val_files.begin(),
                         config.corpus.val_files.end());
  settings.inputs.push_back(config.model.init);
  settings.inputs.push_back(config.model.tokenizer);
  settings.run = run;
  settings.group = process_group_from_environment(config.train.dist_timeout_s);
  TrainingLoop loop(settings);
  std::unique_ptr<PretrainObjective> objective;
  if (config.objective.type == PretrainObjectiveType::kRtd) {
    objective = make_rtd_objective(config, loop.checkpoint());
  } else {
    objective = std::make_unique<MaskedLmObjective>(config, loop.checkpoint());
  }
  objective->distribute(settings.group.get());
  loop.run(*objective);
  const TrainingScheduler& scheduler = loop.scheduler();

  OrderedJson metrics;
  metrics["steps"] = scheduler.step();
  metrics["objective"] = enum_name(kPretrainObjectives, config.objective.type);
  metrics["train_examples"] = objective->examples();
  metrics["train_tokens"] = objective->data().train().tokens();
  metrics["final"] = {{"step", scheduler.step()},
                      {"epoch", scheduler.epoch_progress()},
                      {"val", scheduler.last_metrics()}};
  metrics["best"] = {{"step", scheduler.best_step()},
                     {"epoch", scheduler.best_epoch()},
                     {"val", scheduler.best_metrics()}};
  if (loop.writer()) write_file_atomic(out / "metrics.json", metrics.dump(2) + "\n");

  PretrainResult r;
  r.output_dir = out;
  r.best_dir = out / "best";
  r.final_dir = out / "final";
  r.steps = scheduler.step();
  r.train_examples = objective->examples();
  r.train_tokens = objective->data().train().tokens();
  auto value = [](const Json& m, const char* key) {
    return m.is_object() ? m.value(key, 0.0) : 0.0;
  };
  r.final_val_loss = value(scheduler.last_metrics(), "loss");
  r.best_val_loss = value(scheduler.best_metrics(), "loss");
  r.best_step = scheduler.best_step();
  return r;
}

}  // namespace cohex::train
