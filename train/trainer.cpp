#include "train/trainer.h"

#include <fmt/format.h>

#include <algorithm>
#include <optional>

#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "data/unseen_tasks.h"
#include "eval/metrics.h"
#include "model/auto.h"
#include "model/autocast.h"
#include "train/data.h"
#include "train/evaluate.h"
#include "train/model_init.h"
#include "train/optimizer.h"

namespace cohex::train {
namespace fs = std::filesystem;

namespace {

/// Sequence-pair classification (paper Sec. IV-B): label-smoothed cross entropy of the
/// classifier's logits, validation by macro-F1.
class ClassificationObjective : public Objective {
 public:
  ClassificationObjective(const TrainConfig& config, const std::optional<fs::path>& checkpoint)
      : options_(config.train) {
    init_ = checkpoint ? load_model_folder(*checkpoint) : initialize_model(config.model);
    status("cohex train: {}\n", checkpoint ? "resuming from " + checkpoint->string() : init_.note);
    const model::SequenceClassifier& model = init_.model;
    const std::vector<int64_t> output_index =
        output_index_by_coherence(model->config(), config.model.init);
    coherence_of_output_.resize(kNumCoherence);
    for (int c = 0; c < kNumCoherence; ++c) {
      coherence_of_output_[static_cast<size_t>(output_index[c])] = static_cast<Coherence>(c);
    }
    const int max_len = config.model.max_length;
    // A recorded setting is never changed behind the user's back (predict lowers its default
    // instead): a length the architecture cannot embed fails here, before any folder is made,
    // rather than in the first forward pass.
    if (const int64_t limit = model->max_input_length();
        limit > 0 && (max_len == 0 || max_len > limit)) {
      throw UserError(fmt::format(
          "model.max_length {} exceeds the {} positions of {} (max_position_embeddings in its "
          "config.json); set model.max_length to at most {}",
          max_len == 0 ? std::string("0 (no truncation)") : std::to_string(max_len), limit,
          config.model.init, limit));
    }
    const model::Tokenizer& tokenizer = *init_.tokenizer;
    train_ = encode_split(config.data.train, tokenizer, output_index, max_len,
                          /*allow_empty=*/false);
    val_ = encode_split(config.data.val, tokenizer, output_index, max_len, /*allow_empty=*/false);
    if (!config.data.test.empty()) {
      test_ = encode_split(config.data.test, tokenizer, output_index, max_len,
                           /*allow_empty=*/true);
      // Table IV of the test scoring: the split's held-out task types, never trained on.
      unseen_ = data::resolve_unseen_task_types(config.data.test, config.data.unseen_task_types,
                                                   "data.unseen_task_types");
      data::check_unseen_stay_unseen(train_.rows, unseen_.types, config.data.train,
                                        "Table IV's task types are " + unseen_.source +
                                            "; set data.unseen_task_types to the "
                                            "task types this training data holds out");
    }
    score_options_ =
        ScoreOptions{options_.batch_size, tokenizer.pad_id(), model->uses_token_type_ids(),
                     options_.label_smoothing, options_.bf16};
  }

  int64_t examples() const override { return static_cast<int64_t>(train_.size()); }
  torch::nn::Module& module() override { return *init_.model; }

  std::vector<int64_t> arrange(std::vector<int64_t> order, int64_t batch_size) const override {
    return options_.group_by_length ? group_by_length(std::move(order), train_, batch_size) : order;
  }

  StepLoss loss(const std::vector<int64_t>& rows, int64_t /*step*/) override {
    LabelledBatch batch =
        make_batch(train_, rows, score_options_.pad_id, score_options_.with_token_types);
    torch::Tensor logits;  // [batch, 3] float32
    {
      model::Bf16Autocast autocast(options_.bf16);
      logits = init_.model->forward(batch.inputs).to(torch::kFloat32);
    }
    StepLoss out;
    out.loss = label_smoothed_cross_entropy(logits, batch.targets, options_.label_smoothing);
    out.examples = static_cast<int64_t>(rows.size());
    return out;
  }

  /// Data-parallel runs score the validation split sharded over `group`'s ranks;
  /// the test scoring stays whole, on rank 0 alone.
  void shard_validation(ProcessGroup* group) { validation_group_ = group; }

  Validation validate() override {
    ScoreOptions sharded = score_options_;
    sharded.group = validation_group_;
    SplitScore score = evaluate_split(*init_.model, val_, coherence_of_output_, sharded);
    Validation v;
    v.macro_f1 = score.metrics.macro_f1;
    v.loss = score.loss;
    v.metrics = metrics_json(score.metrics);
    v.metrics["loss"] = score.loss;
    v.summary = fmt::format("val macro-F1 {:.4f}, loss {:.4f}", score.metrics.macro_f1, score.loss);
    return v;
  }

  void save(const fs::path& dir) override {
    model::save_pretrained(*init_.model, *init_.tokenizer, dir);
  }

  /// Test scores of `model` (null without test data).
  Json score_test(model::SequenceClassifierImpl& model) const {
    if (!test_) return Json(nullptr);
    SplitScore s = evaluate_split(model, *test_, coherence_of_output_, score_options_);
    OrderedJson j = metrics_json(s.metrics);
    j["loss"] = s.loss;
    std::vector<Coherence> gold, predicted;
    for (size_t i = 0; i < test_->size(); ++i) {
      const std::string& type = test_->rows[i].task_type;
      if (std::find(unseen_.types.begin(), unseen_.types.end(), type) == unseen_.types.end()) {
        continue;
      }
      gold.push_back(test_->gold[i]);
      predicted.push_back(s.predicted[i]);
    }
    OrderedJson unseen = metrics_json(eval::compute_metrics(gold, predicted));
    unseen["task_types"] = unseen_.types;
    unseen["from"] = unseen_.source;
    j["unseen"] = unseen;
    return Json(j);
  }

  model::SequenceClassifierImpl& model() { return *init_.model; }
  bool has_test() const { return test_.has_value(); }

 private:
  TrainOptions options_;
  InitializedModel init_;
  std::vector<Coherence> coherence_of_output_;
  EncodedSplit train_;
  EncodedSplit val_;
  std::optional<EncodedSplit> test_;
  data::UnseenTaskTypes unseen_;  // the test scoring's Table IV task types
  ScoreOptions score_options_;
  ProcessGroup* validation_group_ = nullptr;
};

}  // namespace

TrainResult run_training(const TrainConfig& config, const RunOptions& run) {
  const TrainOptions& t = config.train;
  const fs::path out(config.output_dir);
  LoopSettings settings;
  settings.command = "train";
  settings.output_dir = out;
  settings.train = t;
  settings.resume_key = resume_key_of(to_json(config));
  settings.config = to_json(config);
  settings.inputs = {config.data.train, config.data.val, config.data.test, config.model.init,
                     config.model.tokenizer};
  settings.run = run;
  settings.group = process_group_from_environment(t.dist_timeout_s);
  TrainingLoop loop(settings);
  ClassificationObjective objective(config, loop.checkpoint());
  objective.shard_validation(settings.group.get());
  loop.run(objective);
  const TrainingScheduler& scheduler = loop.scheduler();

  // Test scores of the final and the best model (the best one is reloaded from best/), by the
  // process that writes the run (rank 0 of a distributed run).
  Json final_test = loop.writer() ? objective.score_test(objective.model()) : Json();
  Json best_test = final_test;
  if (loop.writer() && objective.has_test() && scheduler.best_step() != scheduler.step()) {
    InitializedModel best = load_model_folder(out / "best");
    best_test = objective.score_test(*best.model);
  }
  OrderedJson metrics;
  metrics["steps"] = scheduler.step();
  metrics["select_best"] = enum_name(kSelectBest, t.select_best);
  metrics["final"] = {{"step", scheduler.step()},
                      {"epoch", scheduler.epoch_progress()},
                      {"val", scheduler.last_metrics()},
                      {"test", final_test}};
  metrics["best"] = {{"step", scheduler.best_step()},
                     {"epoch", scheduler.best_epoch()},
                     {"val", scheduler.best_metrics()},
                     {"test", best_test}};
  if (loop.writer()) write_file_atomic(out / "metrics.json", metrics.dump(2) + "\n");

  TrainResult result;
  result.output_dir = out;
  result.best_dir = out / "best";
  result.final_dir = out / "final";
  result.steps = scheduler.step();
  auto macro_f1 = [](const Json& m) { return m.is_object() ? m.value("macro_f1", 0.0) : 0.0; };
  result.final_val_macro_f1 = macro_f1(scheduler.last_metrics());
  result.best_val_macro_f1 = macro_f1(scheduler.best_metrics());
  result.best_step = scheduler.best_step();
  return result;
}

}  // namespace cohex::train
