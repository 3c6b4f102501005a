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

// One run of the loop: the step (zero_grad → loss → backward → all-reduce → clip → AdamW →
// schedule) in take_step, and around it the services and policy in named members — restoring a
// checkpoint, the log line of a step, validation with best selection, checkpoints, the
// interrupt stop. The order of everything that draws from or restores torch's generator is that
// of Hugging Face Trainer's loop, which the resume and golden tests pin bit for bit.
class TrainingLoop::Run {
 public:
  Run(TrainingLoop& loop, Objective& objective);

  /// Continues the policy, optimiser and generator state from `checkpoint`.
  void restore(const fs::path& checkpoint);

  /// Rank 0's weights everywhere; the writer claims the output folder, starts the log (the
  /// checkpoint's, on a resume) and writes run_info.json.
  void open_output();

  /// Steps to the end of the run (or throws TrainingDiverged / Interrupted), then final/.
  void train();

 private:
  /// What one optimiser step measured.
  struct StepRecord {
    double lr = 0.0;
    double loss = 0.0;
    double grad_norm = 0.0;
    double allreduce_s = 0.0;
    double seconds = 0.0;
    StepLoss loss_parts;
  };

  std::vector<int64_t> next_batch();
  StepRecord take_step();
  void log_step(const StepRecord& step);
  void validate();
  void save_checkpoint();
  void stop_if_interrupted();

  const LoopSettings& settings_;
  const TrainOptions& t_;
  const fs::path& out_;
  const std::string& name_;
  const OutputDirRule& rule_;
  Objective& objective_;
  ProcessGroup* group_;
  const bool writes_;
  const int world_;
  const int64_t n_;        // training rows of an epoch
  const int64_t n_local_;  // this rank's share (DistributedSampler: padded to the world size)
  TrainingScheduler& scheduler_;
  AdamW optimizer_;
  // DDP's all-reduce, before clipping, overlapped with backward: every rank steps with the
  // global batch's gradient (each rank's batch a mean over equally many rows).
  std::unique_ptr<OverlappedGradientAverage> reducer_;
  LrSchedule schedule_;
  // The rate of the first step after a resume is the one the checkpoint's own schedule set, as
  // Hugging Face's restored optimizer param groups carry it (see loop.h); the same rate unless
  // train.epochs changed.
  LrSchedule resumed_schedule_;
  int64_t resumed_step_ = -1;
  std::string log_content_;  // the checkpoint's log, until open_output starts the file
  std::optional<TrainLog> log_;
  int64_t checkpointed_step_ = -1;  // the step of the newest complete checkpoint
  std::optional<Progress> progress_;
  std::vector<int64_t> order_;  // the current epoch's visiting order (this rank's shard)
  int64_t order_epoch_ = -1;
};

TrainingLoop::Run::Run(TrainingLoop& loop, Objective& objective)
    : settings_(loop.settings_),
      t_(settings_.train),
      out_(settings_.output_dir),
      name_(settings_.command),
      rule_(loop.rule_),
      objective_(objective),
      group_(settings_.group.get()),
      writes_(loop.writer()),
      world_(group_ ? group_->world_size() : 1),
      n_(objective.examples()),
      n_local_((n_ + world_ - 1) / world_),
      scheduler_(loop.scheduler_.emplace(t_, n_local_)),
      optimizer_(named_parameters_for_decay(objective.module()),
                 AdamWOptions{t_.adam_beta1, t_.adam_beta2, t_.adam_epsilon, t_.weight_decay}),
      schedule_{t_.scheduler, t_.learning_rate, t_.warmup_steps, scheduler_.total_steps()},
      resumed_schedule_(schedule_) {
  if (group_) {
    std::vector<torch::Tensor> params;
    for (const auto& p : optimizer_.params()) params.push_back(p.tensor);
    reducer_ = std::make_unique<OverlappedGradientAverage>(*group_, std::move(params));
  }
}

void TrainingLoop::Run::restore(const fs::path& checkpoint) {
  CheckpointState saved = read_checkpoint(checkpoint);
  const std::string source = (checkpoint / "trainer_state.json").string();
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
  if (saved_world != world_) {
    throw UserError(fmt::format(
        "{}: the checkpoint was made by {} process(es), this run has {}; resume with the same "
        "number of ranks (each rank's share of an epoch depends on it)",
        source, saved_world, world_));
  }
  scheduler_.restore(st.at("scheduler"), source);
  resumed_schedule_.total_steps = scheduler_.saved_total_steps();
  resumed_step_ = scheduler_.step();
  if (scheduler_.saved_total_steps() != scheduler_.total_steps()) {
    status(
        "cohex {}: the checkpoint's run had {} steps; continuing from step {} to {} "
        "(train.epochs {}), the learning-rate schedule recomputed for {} steps\n",
        name_, scheduler_.saved_total_steps(), scheduler_.step(), scheduler_.total_steps(),
        t_.epochs, scheduler_.total_steps());
  }
  optimizer_.load_state(saved.optimizer, (checkpoint / "optimizer.safetensors").string());
  const int rank = group_ ? group_->rank() : 0;
  const Json ranks = st.value("rank_rng_states", Json::array());
  if (ranks.is_array() && ranks.size() == static_cast<size_t>(world_)) {
    if (!ranks[rank].is_string()) {
      throw UserError(fmt::format("{}: key \"rank_rng_states\"[{}] is not a string", source, rank));
    }
    set_cpu_rng_state(ranks[rank].get<std::string>(), source);
  } else if (world_ > 1 && st.contains("rank_rng_states")) {
    throw UserError(fmt::format("{}: key \"rank_rng_states\" does not hold {} generator states",
                                source, world_));
  } else {
    // One process (or a checkpoint from before rank_rng_states): rank 0's state.
    set_cpu_rng_state(st.value("rng_state", std::string()), source);
  }
  log_content_ = saved.log;
}

void TrainingLoop::Run::open_output() {
  if (group_) {
    // Rank 0's weights on every rank (a fresh head is drawn per rank from the same seed, but a
    // checkpoint or init read elsewhere need not be byte-equal), as DDP does at construction.
    std::vector<torch::Tensor> params;
    for (auto& p : objective_.module().parameters()) params.push_back(p);
    for (auto& b : objective_.module().buffers()) params.push_back(b);
    group_->broadcast(params);
  }
  if (!writes_) return;
  claim_output_dir(out_, rule_);
  log_.emplace(out_ / "train_log.jsonl", log_content_);
  write_run_info(out_.string(),
                 settings_.run.command.empty() ? "cohex " + name_ : settings_.run.command,
                 settings_.config, t_.seed);
}

void TrainingLoop::Run::train() {
  // SIGINT/SIGTERM stop the loop after the step in progress, with a checkpoint of it.
  InterruptScope interrupts;
  objective_.module().train();
  progress_.emplace(name_, scheduler_.total_steps());
  progress_->update(scheduler_.step());
  try {
    while (scheduler_.keep_going()) {
      const StepRecord step = take_step();
      log_step(step);
      if (scheduler_.validation_due()) validate();
      stop_if_interrupted();
    }
  } catch (const TrainingDiverged& e) {
    progress_->finish("stopped");
    auto last = newest_checkpoint(out_);
    throw TrainingDiverged(std::string(e.what()) +
                           (last ? "; the last good checkpoint is " + last->string()
                                 : "; no checkpoint was written yet"));
  }
  progress_->finish();
  if (writes_) objective_.save(out_ / "final");
  // The other ranks wait for rank 0's final/ (a caller may read it next).
  if (group_) group_->barrier();
}

// The rows of the next batch: the epoch's order (objective-arranged, this rank's shard), made
// when an epoch begins.
std::vector<int64_t> TrainingLoop::Run::next_batch() {
  if (order_epoch_ != scheduler_.epoch()) {
    order_epoch_ = scheduler_.epoch();
    order_ = objective_.arrange(
        epoch_order(n_, t_.shuffle, static_cast<uint64_t>(t_.seed), order_epoch_), t_.batch_size);
    if (group_) order_ = shard_order(order_, group_->rank(), world_);
  }
  const int64_t first = scheduler_.batch_in_epoch() * t_.batch_size;
  return std::vector<int64_t>(order_.begin() + first,
                              order_.begin() + std::min<int64_t>(n_local_, first + t_.batch_size));
}

// The optimiser step (Hugging Face Trainer's training_step + optimizer/scheduler step).
TrainingLoop::Run::StepRecord TrainingLoop::Run::take_step() {
  const auto started = std::chrono::steady_clock::now();
  const std::vector<int64_t> rows = next_batch();
  StepRecord r;
  r.lr = scheduler_.step() == resumed_step_ ? resumed_schedule_.rate(resumed_step_)
                                            : schedule_.rate(scheduler_.step());
  optimizer_.zero_grad();
  r.loss_parts = objective_.loss(rows, scheduler_.step());
  r.loss = r.loss_parts.loss.item<double>();
  r.loss_parts.loss.backward();
  if (group_) {
    // The buckets backward has not started yet, then the wait for all of them: the all-reduce
    // time backward did not hide.
    const auto reduce_start = std::chrono::steady_clock::now();
    reducer_->finish();
    r.allreduce_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - reduce_start).count();
    r.loss = group_->sum(r.loss) / world_;
    r.loss_parts.examples *= world_;
    r.loss_parts.tokens =
        static_cast<int64_t>(group_->sum(static_cast<double>(r.loss_parts.tokens)));
  }
  scheduler_.check_finite("loss", r.loss);
  r.grad_norm = clip_grad_norm(optimizer_.params(), t_.max_grad_norm);
  scheduler_.check_finite("gradient norm", r.grad_norm);  // would poison the weights
  optimizer_.step(r.lr);
  scheduler_.advance();
  r.seconds = std::max(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), 1e-9);
  return r;
}

// The step's train_log.jsonl line and progress bar.
void TrainingLoop::Run::log_step(const StepRecord& r) {
  const double per_s = static_cast<double>(r.loss_parts.examples) / r.seconds;
  OrderedJson line;
  line["step"] = scheduler_.step();
  line["epoch"] = scheduler_.epoch_progress();
  line["loss"] = r.loss;
  line["lr"] = r.lr;
  line["grad_norm"] = r.grad_norm;
  line["examples_per_s"] = round_to(per_s, 0.01);
  std::string rate = fmt::format("{:.1f} ex/s", per_s);
  if (r.loss_parts.tokens > 0) {
    const double tokens_per_s = static_cast<double>(r.loss_parts.tokens) / r.seconds;
    line["tokens_per_s"] = round_to(tokens_per_s, 0.1);
    rate = fmt::format("{:.0f} tok/s", tokens_per_s);
  }
  if (group_) line["allreduce_s"] = round_to(r.allreduce_s, 1e-4);  // rank 0's wait included
  const OrderedJson& extra = r.loss_parts.extra;
  for (auto it = extra.begin(); it != extra.end(); ++it) line[it.key()] = it.value();
  if (log_) log_->append(line);
  progress_->update(scheduler_.step(), fmt::format("epoch {:.2f} loss {:.4f} {}",
                                                   scheduler_.epoch_progress(), r.loss, rate));
}

// Validation, best model and checkpoint after the step just taken.
void TrainingLoop::Run::validate() {
  Validation v = objective_.validate();
  OrderedJson line;
  line["eval"] = "val";
  line["step"] = scheduler_.step();
  line["epoch"] = scheduler_.epoch_progress();
  for (auto it = v.metrics.begin(); it != v.metrics.end(); ++it) line[it.key()] = it.value();
  if (log_) log_->append(line);
  // On a terminal, clear the progress bar's line first (the next update redraws it).
  status("{}cohex {}: step {} (epoch {:.2f}): {}\n", ::isatty(STDERR_FILENO) ? "\r\033[K" : "",
         name_, scheduler_.step(), scheduler_.epoch_progress(), v.summary);
  if (scheduler_.record_validation(v.macro_f1, v.loss, Json(v.metrics)) && writes_) {
    objective_.save(out_ / "best");
  }
  save_checkpoint();
}

// A complete checkpoint of the step just taken (what --resume continues from).
void TrainingLoop::Run::save_checkpoint() {
  checkpointed_step_ = scheduler_.step();
  // Every rank's generator state: each rank's dropout draws as many values as its own batches
  // hold (padded to their own lengths), so the ranks' generators drift apart, and a resumed
  // rank must continue from its own.
  std::vector<std::string> rng_states = {cpu_rng_state()};
  if (group_) rng_states = group_->gather("rng_state", rng_states.front());
  if (!writes_) return;
  Json state;
  state["format"] = kStateFormat;
  state["cohex_version"] = version();
  state["git_commit"] = git_commit();
  state["scheduler"] = scheduler_.state();
  state["rng_state"] = rng_states.front();
  if (world_ > 1) state["rank_rng_states"] = rng_states;
  state["config"] = settings_.resume_key;
  state["world_size"] = world_;
  write_checkpoint(
      out_ / checkpoint_name(scheduler_.step()), [&](const fs::path& dir) { objective_.save(dir); },
      CheckpointState{state, optimizer_.state(), log_->content()});
  prune_checkpoints(out_, t_.keep_checkpoints);
}

// After SIGINT/SIGTERM: a checkpoint of the step just taken, then Interrupted saying how to go
// on. A signal to one rank stops them all after the same step.
void TrainingLoop::Run::stop_if_interrupted() {
  int sig = pending_interrupt();
  if (group_ && group_->sum(sig ? 1.0 : 0.0) > 0 && !sig) sig = SIGTERM;
  if (!sig) return;
  if (checkpointed_step_ != scheduler_.step()) save_checkpoint();
  progress_->finish("interrupted");
  throw Interrupted(sig, fmt::format("{}: training interrupted after step {} of {}; {} holds a "
                                     "complete checkpoint of it; {}",
                                     signal_name(sig), scheduler_.step(), scheduler_.total_steps(),
                                     (out_ / checkpoint_name(scheduler_.step())).string(),
                                     continue_advice(settings_)));
}

void TrainingLoop::run(Objective& objective) {
  if (settings_.run.resume && !checkpoint_) {
    status("cohex {}: no complete checkpoint in {}; starting from the beginning\n",
           settings_.command, settings_.output_dir.string());
  }
  Run run(*this, objective);
  if (checkpoint_) run.restore(*checkpoint_);
  run.open_output();
  run.train();
}

}  // namespace cohex::train
