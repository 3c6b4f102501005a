#include "train/trainer.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/file_util.h"
#include "core/interrupt.h"
#include "core/output_dir.h"
#include "core/progress.h"
#include "core/run_info.h"
#include "model/auto.h"
#include "model/autocast.h"
#include "model/runtime.h"
#include "train/checkpoint.h"
#include "train/data.h"
#include "train/evaluate.h"
#include "train/model_init.h"
#include "train/optimizer.h"
#include "train/scheduler.h"

namespace cohex::train {
namespace fs = std::filesystem;

namespace {

constexpr const char* kStateFormat = "cohex-trainer-state-v1";

/// train_log.jsonl: kept in memory (a checkpoint stores the log up to its step) and appended
/// to the file line by line, each line with a single write(2), so that a crash leaves at most
/// the lines after the last checkpoint, which --resume replaces.
class TrainLog {
 public:
  TrainLog(fs::path path, std::string content) : path_(std::move(path)), content_(content) {
    write_file_atomic(path_, content_);
  }

  void append(const OrderedJson& line) {
    std::string text = line.dump() + "\n";
    content_ += text;
    int fd = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT, 0644);
    if (fd < 0) throw UserError(path_.string() + ": cannot write (" + std::strerror(errno) + ")");
    ssize_t written = ::write(fd, text.data(), text.size());
    ::close(fd);
    if (written != static_cast<ssize_t>(text.size())) {
      throw UserError(path_.string() + ": write failed (disk full?)");
    }
  }

  const std::string& content() const { return content_; }

 private:
  fs::path path_;
  std::string content_;
};

/// The settings a resumed run must share with the checkpoint (all but where it writes, how many
/// checkpoints it keeps and the thread count).
Json resume_key(const TrainConfig& config) {
  Json j = to_json(config);
  j.erase("output_dir");
  j["train"].erase("threads");
  j["train"].erase("keep_checkpoints");
  return j;
}

double round_to(double value, double unit) { return std::round(value / unit) * unit; }

}  // namespace

TrainResult run_training(const TrainConfig& config, const RunOptions& run) {
  const TrainOptions& t = config.train;
  if (t.threads > 0) model::set_threads(t.threads);
  const fs::path out(config.output_dir);
  // The output-folder rule (core/output_dir.h) is checked now, but the folder is created only
  // once the model and the data have loaded: a bad init or data file leaves nothing behind.
  OutputDirRule rule;
  rule.command = "train";
  rule.flag = "output_dir";
  rule.force = run.force;
  rule.inputs = {config.data.train, config.data.val, config.data.test, config.model.init,
                 config.model.tokenizer};

  std::optional<fs::path> checkpoint;
  if (run.resume) {
    checkpoint = newest_checkpoint(out);
  } else if (fs::exists(out / "train_log.jsonl") || newest_checkpoint(out)) {
    throw UserError(out.string() +
                    ": already holds a training run; pass --resume to continue it, or choose "
                    "another output_dir");
  }
  // A folder holding a cohex checkpoint is a training run's, whoever copied it there: resuming
  // reads it and writes only the trainer's own files.
  if (checkpoint) rule.force = true;
  check_output_dir(out, rule);
  if (run.resume) remove_stale_temporaries(out);

  // The seed fixes a fresh head's initialisation; dropout's stream continues from here (or from
  // the checkpoint's saved generator state).
  torch::manual_seed(static_cast<uint64_t>(t.seed));
  InitializedModel init =
      checkpoint ? load_model_folder(*checkpoint) : initialize_model(config.model);
  model::SequenceClassifier model = init.model;
  const model::Tokenizer& tokenizer = *init.tokenizer;
  status("cohex train: {}\n", checkpoint ? "resuming from " + checkpoint->string() : init.note);
  if (run.resume && !checkpoint) {
    status("cohex train: no complete checkpoint in {}; starting from the beginning\n",
           out.string());
  }

  const std::vector<int64_t> output_index =
      output_index_by_coherence(model->config(), config.model.init);
  std::vector<Coherence> coherence_of_output(kNumCoherence);
  for (int c = 0; c < kNumCoherence; ++c) {
    coherence_of_output[static_cast<size_t>(output_index[c])] = static_cast<Coherence>(c);
  }
  const int max_len = config.model.max_length;
  // A recorded setting is never changed behind the user's back (predict lowers its default
  // instead): a length the architecture cannot embed fails here, before any folder is made,
  // rather than in the first forward pass (issue 22).
  if (const int64_t limit = model->max_input_length();
      limit > 0 && (max_len == 0 || max_len > limit)) {
    throw UserError(fmt::format(
        "model.max_length {} exceeds the {} positions of {} (max_position_embeddings in its "
        "config.json); set model.max_length to at most {}",
        max_len == 0 ? std::string("0 (no truncation)") : std::to_string(max_len), limit,
        config.model.init, limit));
  }
  EncodedSplit train_split = encode_split(config.data.train, tokenizer, output_index, max_len,
                                          /*allow_empty=*/false);
  EncodedSplit val_split = encode_split(config.data.val, tokenizer, output_index, max_len,
                                        /*allow_empty=*/false);
  std::optional<EncodedSplit> test_split;
  if (!config.data.test.empty()) {
    test_split = encode_split(config.data.test, tokenizer, output_index, max_len,
                              /*allow_empty=*/true);
  }

  TrainingScheduler scheduler(t, static_cast<int64_t>(train_split.size()));
  AdamW optimizer(named_parameters_for_decay(*model),
                  AdamWOptions{t.adam_beta1, t.adam_beta2, t.adam_epsilon, t.weight_decay});
  const LrSchedule schedule{t.scheduler, t.learning_rate, t.warmup_steps, scheduler.total_steps()};

  std::string log_content;
  if (checkpoint) {
    CheckpointState saved = read_checkpoint(*checkpoint);
    const std::string source = (*checkpoint / "trainer_state.json").string();
    const Json& st = saved.trainer_state;
    if (st.value("format", std::string()) != kStateFormat) {
      throw UserError(source + ": not a cohex trainer state (" + kStateFormat + ")");
    }
    Json patch = Json::diff(st.value("config", Json()), resume_key(config));
    if (!patch.empty()) {
      const Json& op = patch.front();
      throw UserError(fmt::format(
          "{}: the checkpoint was made with another config ({} differs: now {}); resume with "
          "the same config",
          source, op.value("path", std::string("?")), op.value("value", Json()).dump()));
    }
    scheduler.restore(st.at("scheduler"), source);
    optimizer.load_state(saved.optimizer, (*checkpoint / "optimizer.safetensors").string());
    set_cpu_rng_state(st.value("rng_state", std::string()), source);
    log_content = saved.log;
  }
  claim_output_dir(out, rule);
  TrainLog log(out / "train_log.jsonl", log_content);
  write_run_info(out.string(), run.command.empty() ? "cohex train" : run.command, to_json(config),
                 t.seed);

  const long long pad_id = tokenizer.pad_id();
  const bool token_types = model->uses_token_type_ids();
  const ScoreOptions score_options{t.batch_size, pad_id, token_types, t.label_smoothing, t.bf16};
  const int64_t n = static_cast<int64_t>(train_split.size());

  // A complete checkpoint of the step just taken (what --resume continues from).
  int64_t checkpointed_step = -1;
  auto save_checkpoint = [&] {
    Json state;
    state["format"] = kStateFormat;
    state["cohex_version"] = version();
    state["git_commit"] = git_commit();
    state["scheduler"] = scheduler.state();
    state["rng_state"] = cpu_rng_state();
    state["config"] = resume_key(config);
    write_checkpoint(out / checkpoint_name(scheduler.step()), *model, tokenizer,
                     CheckpointState{state, optimizer.state(), log.content()});
    prune_checkpoints(out, t.keep_checkpoints);
    checkpointed_step = scheduler.step();
  };

  // Validation, best model and checkpoint after the step just taken.
  auto validate = [&] {
    SplitScore score = evaluate_split(*model, val_split, coherence_of_output, score_options);
    OrderedJson metrics = metrics_json(score.metrics);
    metrics["loss"] = score.loss;
    OrderedJson line;
    line["eval"] = "val";
    line["step"] = scheduler.step();
    line["epoch"] = scheduler.epoch_progress();
    for (auto it = metrics.begin(); it != metrics.end(); ++it) line[it.key()] = it.value();
    log.append(line);
    // On a terminal, clear the progress bar's line first (the next update redraws it).
    status("{}cohex train: step {} (epoch {:.2f}): val macro-F1 {:.4f}, loss {:.4f}\n",
           ::isatty(STDERR_FILENO) ? "\r\033[K" : "", scheduler.step(), scheduler.epoch_progress(),
           score.metrics.macro_f1, score.loss);
    if (scheduler.record_validation(score.metrics.macro_f1, score.loss, Json(metrics))) {
      model::save_pretrained(*model, tokenizer, out / "best");
    }
    save_checkpoint();
  };

  // SIGINT/SIGTERM stop the loop after the step in progress, with a checkpoint of it.
  InterruptScope interrupts;
  model->train();
  Progress progress("train", scheduler.total_steps());
  progress.update(scheduler.step());
  std::vector<int64_t> order;
  int64_t order_epoch = -1;
  try {
    while (scheduler.keep_going()) {
      const auto started = std::chrono::steady_clock::now();
      if (order_epoch != scheduler.epoch()) {
        order_epoch = scheduler.epoch();
        order = epoch_order(n, t.shuffle, static_cast<uint64_t>(t.seed), order_epoch);
        if (t.group_by_length) order = group_by_length(std::move(order), train_split, t.batch_size);
      }
      const int64_t first = scheduler.batch_in_epoch() * t.batch_size;
      std::vector<int64_t> rows(order.begin() + first,
                                order.begin() + std::min<int64_t>(n, first + t.batch_size));
      LabelledBatch batch = make_batch(train_split, rows, pad_id, token_types);

      // The optimiser step (Hugging Face Trainer's training_step + optimizer/scheduler step).
      const double lr = schedule.rate(scheduler.step());
      optimizer.zero_grad();
      torch::Tensor logits;  // [batch, 3] float32
      {
        model::Bf16Autocast autocast(t.bf16);
        logits = model->forward(batch.inputs).to(torch::kFloat32);
      }
      torch::Tensor loss = label_smoothed_cross_entropy(logits, batch.targets, t.label_smoothing);
      const double loss_value = loss.item<double>();
      scheduler.check_finite("loss", loss_value);
      loss.backward();
      const double grad_norm = clip_grad_norm(optimizer.params(), t.max_grad_norm);
      scheduler.check_finite("gradient norm", grad_norm);  // would poison the weights
      optimizer.step(lr);
      scheduler.advance();

      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      const double per_s = static_cast<double>(rows.size()) / std::max(seconds, 1e-9);
      OrderedJson line;
      line["step"] = scheduler.step();
      line["epoch"] = scheduler.epoch_progress();
      line["loss"] = loss_value;
      line["lr"] = lr;
      line["grad_norm"] = grad_norm;
      line["examples_per_s"] = round_to(per_s, 0.01);
      log.append(line);
      progress.update(scheduler.step(), fmt::format("epoch {:.2f} loss {:.4f} {:.1f} ex/s",
                                                    scheduler.epoch_progress(), loss_value, per_s));
      if (scheduler.validation_due()) validate();
      if (const int sig = pending_interrupt()) {
        if (checkpointed_step != scheduler.step()) save_checkpoint();
        progress.finish("interrupted");
        throw Interrupted(
            sig, fmt::format("{}: training interrupted after step {} of {}; {} holds a complete "
                             "checkpoint of it; continue with the same command and --resume",
                             signal_name(sig), scheduler.step(), scheduler.total_steps(),
                             (out / checkpoint_name(scheduler.step())).string()));
      }
    }
  } catch (const TrainingDiverged& e) {
    progress.finish("stopped");
    auto last = newest_checkpoint(out);
    throw TrainingDiverged(std::string(e.what()) +
                           (last ? "; the last good checkpoint is " + last->string()
                                 : "; no checkpoint was written yet"));
  }
  progress.finish();

  model::save_pretrained(*model, tokenizer, out / "final");

  // Test scores of the final and the best model (the best one is reloaded from best/).
  auto score_test = [&](model::SequenceClassifierImpl& m) -> Json {
    if (!test_split) return Json(nullptr);
    SplitScore s = evaluate_split(m, *test_split, coherence_of_output, score_options);
    OrderedJson j = metrics_json(s.metrics);
    j["loss"] = s.loss;
    return Json(j);
  };
  Json final_test = score_test(*model);
  Json best_test = final_test;
  if (test_split && scheduler.best_step() != scheduler.step()) {
    InitializedModel best = load_model_folder(out / "best");
    best_test = score_test(*best.model);
  }
  OrderedJson metrics;
  metrics["steps"] = scheduler.step();
  metrics["select_best"] = t.select_best;
  metrics["final"] = {{"step", scheduler.step()},
                      {"epoch", scheduler.epoch_progress()},
                      {"val", scheduler.last_metrics()},
                      {"test", final_test}};
  metrics["best"] = {{"step", scheduler.best_step()},
                     {"epoch", scheduler.best_epoch()},
                     {"val", scheduler.best_metrics()},
                     {"test", best_test}};
  write_file_atomic(out / "metrics.json", metrics.dump(2) + "\n");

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
