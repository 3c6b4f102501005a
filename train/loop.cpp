#include "train/loop.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>

#include "core/error.h"
#include "core/fault_injection.h"
#include "core/file_util.h"
#include "core/interrupt.h"
#include "core/output_dir.h"
#include "core/progress.h"
#include "core/run_info.h"
#include "model/runtime.h"
#include "train/checkpoint.h"
#include "train/data.h"
#include "train/grad_reducer.h"
#include "train/optimizer.h"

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
    int fault = injected_fault("open", path_.string());
    int fd = fault ? -1 : ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT, 0644);
    if (fd < 0) {
      throw UserError(path_.string() + ": cannot write (" + std::strerror(fault ? fault : errno) +
                      ")");
    }
    fault = injected_fault("write", path_.string());
    ssize_t written = fault ? -1 : ::write(fd, text.data(), text.size());
    const int e = fault ? fault : errno;
    ::close(fd);
    if (written != static_cast<ssize_t>(text.size())) {
      throw UserError(path_.string() + ": write failed (" +
                      (written < 0 ? std::strerror(e) : "short write: disk full?") + ")");
    }
  }

  const std::string& content() const { return content_; }

 private:
  fs::path path_;
  std::string content_;
};

double round_to(double value, double unit) { return std::round(value / unit) * unit; }

// The part of a resume key that fixes the steps already taken: all but train.epochs (a resume
// may extend or shorten the run) and train.eval_every (when to validate and checkpoint next).
Json past_of(Json key) {
  if (key.contains("train") && key["train"].is_object()) {
    key["train"].erase("epochs");
    key["train"].erase("eval_every");
  }
  return key;
}

// How to go on after an interrupt, as a command to run. Run as `cohex train` or `cohex pretrain`,
// the loop's own command with --resume continues from the checkpoint; run inside another command
// (recipe, experiment, quickstart), that command has no --resume and continues (or restarts)
// when it is run again.
std::string continue_advice(const LoopSettings& settings) {
  const std::string own = "cohex " + settings.command;
  const std::string& line = settings.run.command;
  if (line.empty()) return "continue with `" + own + "` and --resume";
  if (line == own || line.rfind(own + " ", 0) == 0) {
    const bool resumes = (" " + line + " ").find(" --resume ") != std::string::npos;
    return "continue with `" + (resumes ? line : line + " --resume") + "`";
  }
  return "run `" + line + "` again to go on";
}

}  // namespace

Json resume_key_of(Json config) {
  config.erase("output_dir");
  config["train"].erase("threads");
  config["train"].erase("keep_checkpoints");
  config["train"].erase("dist_timeout_s");
  return config;
}

std::vector<int64_t> Objective::arrange(std::vector<int64_t> order, int64_t /*batch_size*/) const {
  return order;
}

TrainingLoop::TrainingLoop(LoopSettings settings) : settings_(std::move(settings)) {
  const TrainOptions& t = settings_.train;
  if (t.threads > 0) model::set_threads(t.threads);
  // The seed fixes a fresh model's (or head's) initialisation; dropout's stream continues from
  // here (or from the checkpoint's saved generator state). Nothing below draws from it.
  torch::manual_seed(static_cast<uint64_t>(t.seed));
  ProcessGroup* group = settings_.group.get();
  if (group) {
    // Every rank must train the same thing: compare each rank's config with rank 0's.
    const std::vector<std::string> configs = group->gather("config", settings_.resume_key.dump());
    const Json first = Json::parse(configs[0]);
    for (int r = 1; r < group->world_size(); ++r) {
      const Json other = Json::parse(configs[r]);
      const Json patch = Json::diff(first, other);
      if (patch.empty()) continue;
      const Json::json_pointer at(patch.front().value("path", std::string()));
      auto value_of = [&](const Json& j) { return j.contains(at) ? j.at(at).dump() : "(none)"; };
      throw UserError(fmt::format(
          "distributed training: rank {}'s config differs from rank 0's at {} (rank 0: {}, "
          "rank {}: {}); start every rank with the same config",
          r, at.to_string(), value_of(first), r, value_of(other)));
    }
    if (!writer()) {
      // Rank 0 checks the output folder and chooses the checkpoint; the others follow it.
      Progress::set_quiet(true);
      const std::string chosen = group->from_rank0("checkpoint", "");
      if (chosen.rfind("error:", 0) == 0) throw UserError(chosen.substr(6));
      if (!chosen.empty()) checkpoint_ = fs::path(chosen);
      return;
    }
  }
  try {
    check_output_dir_and_resume();
  } catch (const UserError& e) {
    if (group) group->from_rank0("checkpoint", std::string("error:") + e.what());
    throw;
  }
  if (group) group->from_rank0("checkpoint", checkpoint_ ? checkpoint_->string() : "");
}

void TrainingLoop::check_output_dir_and_resume() {
  const fs::path& out = settings_.output_dir;
  // The output-folder rule (core/output_dir.h) is checked now, but the folder is created only
  // once the objective's model and data have loaded: a bad init or data file leaves nothing.
  rule_.command = settings_.command;
  rule_.flag = "output_dir";
  rule_.force = settings_.run.force;
  rule_.inputs = settings_.inputs;
  if (settings_.run.resume) {
    checkpoint_ = newest_checkpoint(out);
  } else if (fs::exists(out / "train_log.jsonl") || newest_checkpoint(out)) {
    throw UserError(out.string() +
                    ": already holds a training run; pass --resume to continue it, or choose "
                    "another output_dir");
  }
  // A folder holding a cohex checkpoint is a training run's, whoever copied it there: resuming
  // reads it and writes only the trainer's own files.
  if (checkpoint_) rule_.force = true;
  check_output_dir(out, rule_);
  if (settings_.run.resume) remove_stale_temporaries(out);
}

void TrainingLoop::run(Objective& objective) {
  const TrainOptions& t = settings_.train;
  const fs::path& out = settings_.output_dir;
  const std::string& name = settings_.command;
  if (settings_.run.resume && !checkpoint_) {
    status("cohex {}: no complete checkpoint in {}; starting from the beginning\n", name,
           out.string());
  }
  ProcessGroup* group = settings_.group.get();
  const bool writes = writer();
  const int world = group ? group->world_size() : 1;
  const int64_t n = objective.examples();
  // Each rank's share of an epoch (DistributedSampler: padded to a multiple of the world size).
  const int64_t n_local = (n + world - 1) / world;
  scheduler_.emplace(t, n_local);
  TrainingScheduler& scheduler = *scheduler_;
  AdamW optimizer(named_parameters_for_decay(objective.module()),
                  AdamWOptions{t.adam_beta1, t.adam_beta2, t.adam_epsilon, t.weight_decay});
  // DDP's all-reduce, before clipping, overlapped with backward: every rank steps with the
  // global batch's gradient (each rank's batch a mean over equally many rows).
  std::unique_ptr<OverlappedGradientAverage> reducer;
  if (group) {
    std::vector<torch::Tensor> params;
    for (const auto& p : optimizer.params()) params.push_back(p.tensor);
    reducer = std::make_unique<OverlappedGradientAverage>(*group, std::move(params));
  }
  const LrSchedule schedule{t.scheduler, t.learning_rate, t.warmup_steps, scheduler.total_steps()};
  // The rate of the first step after a resume is the one the checkpoint's own schedule set, as
  // Hugging Face's restored optimizer param groups carry it (see loop.h); the same rate unless
  // train.epochs changed.
  LrSchedule resumed_schedule = schedule;
  int64_t resumed_step = -1;

  std::string log_content;
  if (checkpoint_) {
    CheckpointState saved = read_checkpoint(*checkpoint_);
    const std::string source = (*checkpoint_ / "trainer_state.json").string();
    const Json& st = saved.trainer_state;
    if (st.value("format", std::string()) != kStateFormat) {
      throw UserError(source + ": not a cohex trainer state (" + kStateFormat + ")");
    }
    Json patch = Json::diff(past_of(st.value("config", Json())), past_of(settings_.resume_key));
    if (!patch.empty()) {
      const Json& op = patch.front();
      throw UserError(fmt::format(
          "{}: the checkpoint was made with another config ({} differs: now {}); resume with "
          "the same config",
          source, op.value("path", std::string("?")), op.value("value", Json()).dump()));
    }
    const int saved_world = st.value("world_size", 1);
    if (saved_world != world) {
      throw UserError(fmt::format(
          "{}: the checkpoint was made by {} process(es), this run has {}; resume with the same "
          "number of ranks (each rank's share of an epoch depends on it)",
          source, saved_world, world));
    }
    scheduler.restore(st.at("scheduler"), source);
    resumed_schedule.total_steps = scheduler.saved_total_steps();
    resumed_step = scheduler.step();
    if (scheduler.saved_total_steps() != scheduler.total_steps()) {
      status(
          "cohex {}: the checkpoint's run had {} steps; continuing from step {} to {} "
          "(train.epochs {}), the learning-rate schedule recomputed for {} steps\n",
          name, scheduler.saved_total_steps(), scheduler.step(), scheduler.total_steps(), t.epochs,
          scheduler.total_steps());
    }
    optimizer.load_state(saved.optimizer, (*checkpoint_ / "optimizer.safetensors").string());
    const int rank = group ? group->rank() : 0;
    const Json ranks = st.value("rank_rng_states", Json::array());
    if (ranks.is_array() && ranks.size() == static_cast<size_t>(world)) {
      if (!ranks[rank].is_string()) {
        throw UserError(
            fmt::format("{}: key \"rank_rng_states\"[{}] is not a string", source, rank));
      }
      set_cpu_rng_state(ranks[rank].get<std::string>(), source);
    } else if (world > 1 && st.contains("rank_rng_states")) {
      throw UserError(fmt::format("{}: key \"rank_rng_states\" does not hold {} generator states",
                                  source, world));
    } else {
      // One process (or a checkpoint from before rank_rng_states): rank 0's state.
      set_cpu_rng_state(st.value("rng_state", std::string()), source);
    }
    log_content = saved.log;
  }
  if (group) {
    // Rank 0's weights on every rank (a fresh head is drawn per rank from the same seed, but a
    // checkpoint or init read elsewhere need not be byte-equal), as DDP does at construction.
    std::vector<torch::Tensor> params;
    for (auto& p : objective.module().parameters()) params.push_back(p);
    for (auto& b : objective.module().buffers()) params.push_back(b);
    group->broadcast(params);
  }
  std::optional<TrainLog> log;
  if (writes) {
    claim_output_dir(out, rule_);
    log.emplace(out / "train_log.jsonl", log_content);
    write_run_info(out.string(),
                   settings_.run.command.empty() ? "cohex " + name : settings_.run.command,
                   settings_.config, t.seed);
  }

  // A complete checkpoint of the step just taken (what --resume continues from).
  int64_t checkpointed_step = -1;
  auto save_checkpoint = [&] {
    checkpointed_step = scheduler.step();
    // Every rank's generator state: each rank's dropout draws as many values as its own
    // batches hold (padded to their own lengths), so the ranks' generators drift apart, and a
    // resumed rank must continue from its own (issue 17).
    std::vector<std::string> rng_states = {cpu_rng_state()};
    if (group) rng_states = group->gather("rng_state", rng_states.front());
    if (!writes) return;
    Json state;
    state["format"] = kStateFormat;
    state["cohex_version"] = version();
    state["git_commit"] = git_commit();
    state["scheduler"] = scheduler.state();
    state["rng_state"] = rng_states.front();
    if (world > 1) state["rank_rng_states"] = rng_states;
    state["config"] = settings_.resume_key;
    state["world_size"] = world;
    write_checkpoint(
        out / checkpoint_name(scheduler.step()), [&](const fs::path& dir) { objective.save(dir); },
        CheckpointState{state, optimizer.state(), log->content()});
    prune_checkpoints(out, t.keep_checkpoints);
  };

  // Validation, best model and checkpoint after the step just taken.
  auto validate = [&] {
    Validation v = objective.validate();
    OrderedJson line;
    line["eval"] = "val";
    line["step"] = scheduler.step();
    line["epoch"] = scheduler.epoch_progress();
    for (auto it = v.metrics.begin(); it != v.metrics.end(); ++it) line[it.key()] = it.value();
    if (log) log->append(line);
    // On a terminal, clear the progress bar's line first (the next update redraws it).
    status("{}cohex {}: step {} (epoch {:.2f}): {}\n", ::isatty(STDERR_FILENO) ? "\r\033[K" : "",
           name, scheduler.step(), scheduler.epoch_progress(), v.summary);
    if (scheduler.record_validation(v.macro_f1, v.loss, Json(v.metrics)) && writes) {
      objective.save(out / "best");
    }
    save_checkpoint();
  };

  // SIGINT/SIGTERM stop the loop after the step in progress, with a checkpoint of it.
  InterruptScope interrupts;
  objective.module().train();
  Progress progress(name, scheduler.total_steps());
  progress.update(scheduler.step());
  std::vector<int64_t> order;
  int64_t order_epoch = -1;
  try {
    while (scheduler.keep_going()) {
      const auto started = std::chrono::steady_clock::now();
      if (order_epoch != scheduler.epoch()) {
        order_epoch = scheduler.epoch();
        order = objective.arrange(
            epoch_order(n, t.shuffle, static_cast<uint64_t>(t.seed), order_epoch), t.batch_size);
        if (group) order = shard_order(order, group->rank(), world);
      }
      const int64_t first = scheduler.batch_in_epoch() * t.batch_size;
      std::vector<int64_t> rows(order.begin() + first,
                                order.begin() + std::min<int64_t>(n_local, first + t.batch_size));

      // The optimiser step (Hugging Face Trainer's training_step + optimizer/scheduler step).
      const double lr = scheduler.step() == resumed_step ? resumed_schedule.rate(resumed_step)
                                                         : schedule.rate(scheduler.step());
      optimizer.zero_grad();
      StepLoss step = objective.loss(rows, scheduler.step());
      double loss_value = step.loss.item<double>();
      step.loss.backward();
      double allreduce_s = 0.0;
      if (group) {
        // The buckets backward has not started yet, then the wait for all of them: the
        // all-reduce time backward did not hide.
        const auto reduce_start = std::chrono::steady_clock::now();
        reducer->finish();
        allreduce_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - reduce_start).count();
        loss_value = group->sum(loss_value) / world;
        step.examples *= world;
        step.tokens = static_cast<int64_t>(group->sum(static_cast<double>(step.tokens)));
      }
      scheduler.check_finite("loss", loss_value);
      const double grad_norm = clip_grad_norm(optimizer.params(), t.max_grad_norm);
      scheduler.check_finite("gradient norm", grad_norm);  // would poison the weights
      optimizer.step(lr);
      scheduler.advance();

      const double seconds = std::max(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), 1e-9);
      const double per_s = static_cast<double>(step.examples) / seconds;
      OrderedJson line;
      line["step"] = scheduler.step();
      line["epoch"] = scheduler.epoch_progress();
      line["loss"] = loss_value;
      line["lr"] = lr;
      line["grad_norm"] = grad_norm;
      line["examples_per_s"] = round_to(per_s, 0.01);
      std::string rate = fmt::format("{:.1f} ex/s", per_s);
      if (step.tokens > 0) {
        const double tokens_per_s = static_cast<double>(step.tokens) / seconds;
        line["tokens_per_s"] = round_to(tokens_per_s, 0.1);
        rate = fmt::format("{:.0f} tok/s", tokens_per_s);
      }
      if (group) line["allreduce_s"] = round_to(allreduce_s, 1e-4);  // rank 0's wait included
      for (auto it = step.extra.begin(); it != step.extra.end(); ++it) line[it.key()] = it.value();
      if (log) log->append(line);
      progress.update(scheduler.step(), fmt::format("epoch {:.2f} loss {:.4f} {}",
                                                    scheduler.epoch_progress(), loss_value, rate));
      if (scheduler.validation_due()) validate();
      int sig = pending_interrupt();
      // A signal to one rank stops them all after the same step.
      if (group && group->sum(sig ? 1.0 : 0.0) > 0 && !sig) sig = SIGTERM;
      if (sig) {
        if (checkpointed_step != scheduler.step()) save_checkpoint();
        progress.finish("interrupted");
        throw Interrupted(
            sig, fmt::format("{}: training interrupted after step {} of {}; {} holds a complete "
                             "checkpoint of it; {}",
                             signal_name(sig), scheduler.step(), scheduler.total_steps(),
                             (out / checkpoint_name(scheduler.step())).string(),
                             continue_advice(settings_)));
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
  if (writes) objective.save(out / "final");
  // The other ranks wait for rank 0's final/ (a caller may read it next).
  if (group) group->barrier();
}

}  // namespace cohex::train
