#include "pipeline/experiment.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>

#include "core/error.h"
#include "core/file_util.h"
#include "core/interrupt.h"
#include "core/job_pool.h"
#include "core/output_dir.h"
#include "core/progress.h"
#include "core/run_info.h"
#include "core/sha256.h"
#include "data/dataset.h"
#include "generator/generator.h"
#include "data/numpy_random.h"
#include "data/pairs.h"
#include "rules/rule_checker.h"
#include "data/split.h"
#include "data/stats.h"
#include "data/unseen_tasks.h"
#include "eval/paper_numbers.h"
#include "eval/predictions_file.h"
#include "eval/run_eval.h"
#include "model/deberta_v3_vocab.h"
#include "pipeline/experiment_data.h"
#include "pipeline/html_report.h"
#include "pipeline/run_fingerprint.h"
#include "pipeline/train_jobs.h"
#include "train/options.h"
#include "train/trainer.h"

namespace cohex::pipeline {
namespace fs = std::filesystem;

namespace {

// A folder name for a system: letters and digits kept, runs of anything else → '-'.
std::string slug(const std::string& name) { return file_slug(name, "system"); }

}  // namespace

// How to fix a training split that holds an unseen task type.
constexpr const char* kUnseenHint =
    "give the generator config \"exclude_task_types\", make the split with those task types "
    "held out (`cohex split --unseen-task-types`), or set \"data.unseen_task_types\"";

// What the real run will read, checked before anything runs, a dry run included: the
// split files (or the datasets to split) and every fine-tuned system's recipe with its `set`
// overrides, parsed as the run will parse them (unknown keys and bad values are errors here).
static void check_experiment_inputs(const ExperimentConfig& config,
                                    const std::vector<bool>& runnable,
                                    const std::string& config_path) {
  const std::string where = config_path.empty() ? "experiment config" : config_path;
  if (!config.data.split_dir.empty()) {
    const fs::path dir = resolve_data_path(config.data.split_dir, "");
    for (const char* name : {"train.csv", "val.csv", "test.csv"}) {
      if (!fs::is_regular_file(dir / name)) {
        throw UserError(fmt::format("{}: data.split_dir: {}: split file not found", where,
                                    (dir / name).string()));
      }
    }
  } else {
    for (const auto& [key, path] : {std::pair{"rf", config.data.rf}, {"cf", config.data.cf}}) {
      const std::string resolved = resolve_data_path(path, "");
      if (!fs::is_regular_file(resolved)) {
        throw UserError(fmt::format("{}: data.{}: file not found: {}", where, key, resolved));
      }
    }
  }
  for (size_t i = 0; i < config.systems.size(); ++i) {
    const SystemConfig& sys = config.systems[i];
    if (!runnable[i] || sys.mode != SystemMode::kFineTune) continue;
    Json doc = read_json_file(sys.recipe);
    // The experiment fills the data, the init and the output folder of every run itself.
    for (const char* filled : {"data.train=-", "data.val=-", "model.init=-", "output_dir=-"}) {
      apply_override(&doc, filled);
    }
    const std::string source = sys.source + ": recipe " + sys.recipe + " with the system's \"set\"";
    for (const std::string& o : sys.set) {
      try {
        apply_override(&doc, o);
      } catch (const UserError& e) {
        throw UserError(source + ": " + e.what());
      }
    }
    train::parse_train_config(doc, source);
  }
}

// How a run of the experiment is scored on the test split (its folder's eval/).
static eval::EvalCommandOptions test_eval_options(const std::string& system_name,
                                                  const std::string& test_path,
                                                  const fs::path& run_dir,
                                                  const std::vector<std::string>& unseen_task_types,
                                                  const std::vector<std::string>& novel_reference) {
  eval::EvalCommandOptions eo;
  eo.data_path = test_path;
  eo.out_dir = (run_dir / "eval").string();
  eo.system_name = system_name;
  eo.unseen_task_types = unseen_task_types;
  eo.allow_seen_unseen = true;  // the experiment checked its training data (run_experiment)
  eo.train_paths = novel_reference;
  eo.force = true;  // inside the experiment's claimed folder
  return eo;
}

// The "rules" row: the rule checker's labels of the test pairs, the pairs it cannot read scored
// as N, and its coverage as a note.
static RunResult run_rules_system(const SystemConfig& sys,
                                  const std::string& test_path,
                                  const std::vector<PairRecord>& test,
                                  const std::vector<std::string>& novel_reference,
                                  const std::vector<std::string>& unseen_task_types,
                                  const fs::path& out_dir,
                                  const std::string& command,
                                  std::vector<std::string>* notes) {
  const fs::path run_dir = out_dir / "runs" / slug(sys.name) / "rules";
  fs::create_directories(run_dir);
  rules::RuleCheckOptions check;
  check.free_text = sys.free_text;
  const rules::RuleCheckRun checked = rules::check_pairs(test, check);
  const fs::path predictions = run_dir / "predictions.jsonl";
  write_file_atomic(predictions, rules::format_rule_predictions(test, checked.results));
  const rules::RuleTally& t = checked.summary.total;
  notes->push_back(fmt::format(
      "{}: the rule checker read {} of {} test pairs ({:.1f}%); the {} it could not read are "
      "scored as N",
      sys.name, t.read, t.pairs, t.read_pct(), t.pairs - t.read));
  eval::EvalCommandOptions eo =
      test_eval_options(sys.name, test_path, run_dir, unseen_task_types, novel_reference);
  eo.predictions_path = predictions.string();
  RunResult run;
  run.seed = 0;
  run.eval = eval::run_eval(eo, command);
  run.predictions = eval::read_predictions_jsonl(predictions.string(), test);
  run.dir = run_dir.string();
  return run;
}

// A "hybrid" row: the rule checker's label on the test pairs it reads and the fallback system's
// prediction on the rest (cohex eval --rules-first over each of the fallback's runs), so the
// row has the fallback's seeds and trains nothing.
static void run_hybrid_system(const SystemConfig& sys,
                              const SystemResult& fallback,
                              const std::string& test_path,
                              const std::vector<PairRecord>& test,
                              const std::vector<std::string>& novel_reference,
                              const std::vector<std::string>& unseen_task_types,
                              const fs::path& out_dir,
                              const std::string& command,
                              SystemResult* result) {
  if (fallback.runs.empty()) {
    result->skipped = true;
    result->skip_reason = "its fallback system " + fallback.name + " has no finished run";
    return;
  }
  rules::RuleCheckOptions check;
  check.free_text = sys.free_text;
  const rules::RuleTally read = rules::check_pairs(test, check).summary.total;
  result->notes.push_back(fmt::format(
      "{}: the rule checker labels the {} of {} test pairs it reads ({:.1f}%), {} the other {}",
      sys.name, read.read, read.pairs, read.read_pct(), fallback.name, read.pairs - read.read));
  for (const RunResult& base : fallback.runs) {
    const fs::path run_dir = out_dir / "runs" / slug(sys.name) / fs::path(base.dir).filename();
    fs::create_directories(run_dir);
    eval::EvalCommandOptions eo =
        test_eval_options(sys.name, test_path, run_dir, unseen_task_types, novel_reference);
    eo.predictions_path = (fs::path(base.dir) / "eval" / "predictions.jsonl").string();
    eo.rules_first = true;
    eo.rules_free_text = sys.free_text;
    RunResult run;
    run.seed = base.seed;
    run.eval = eval::run_eval(eo, command);
    run.predictions =
        eval::read_predictions_jsonl((run_dir / "eval" / "predictions.jsonl").string(), test);
    run.dir = run_dir.string();
    result->runs.push_back(std::move(run));
  }
}

std::string system_model_dir(const SystemConfig& system, const std::string& models_dir) {
  if (!system.architecture.empty()) return system.architecture;
  fs::path p(system.model);
  if (p.is_absolute() || fs::exists(p / "config.json")) return p.string();
  return (fs::path(models_dir) / p).string();
}

std::vector<std::string> apply_init_override(ExperimentConfig* config, const std::string& init) {
  if (init.empty()) return {};
  if (!fs::is_regular_file(fs::path(init) / "config.json")) {
    throw UserError("--init " + init +
                    ": not a model folder (no config.json); give a checkpoint folder, e.g. a "
                    "`cohex train` run's best/ or an offline pre-trained encoder");
  }
  const std::string dir = fs::absolute(init).lexically_normal().string();
  std::vector<std::string> replaced;
  for (auto& s : config->systems) {
    const bool checkpoint = s.mode == SystemMode::kZeroShot || s.mode == SystemMode::kFineTune;
    if (!checkpoint || !s.architecture.empty()) continue;
    s.model = dir;
    replaced.push_back(s.name);
  }
  return replaced;
}

// A system's run folder for `seed` (zero-shot systems have one run).
static fs::path system_run_dir(const fs::path& out_dir, const SystemConfig& sys, long long seed) {
  return out_dir / "runs" / slug(sys.name) /
         (sys.mode == SystemMode::kZeroShot ? std::string(mode_name(sys.mode))
                                            : fmt::format("seed-{}", seed));
}

static bool training_finished(const fs::path& run_dir) {
  return fs::exists(run_dir / "train" / "metrics.json") &&
         fs::exists(run_dir / "train" / "best" / "config.json");
}

// One fine-tune run of the experiment, planned before any run trains: what its training is
// given beside the system's recipe file (its data: the split's training file, or the system's
// filtered and generated pairs, written beside the run as train.tsv; and the --set values, the
// same in this process and in a `cohex train` job), its fingerprint, and whether what its folder
// holds is reused.
struct FineTuneRun {
  size_t system = 0;
  long long seed = 0;
  size_t index = 0, count = 0;  // "seed k (index of count)"
  fs::path dir;
  std::vector<std::string> overrides;
  std::string train_tsv;  // the content of dir/train.tsv to write ("" = the split's file)
  Json fingerprint;
  Reuse reuse = Reuse::kFresh;
};

static FineTuneRun plan_fine_tune_run(const SystemConfig& sys,
                                      long long seed,
                                      const fs::path& run_dir,
                                      const std::string& model_dir,
                                      const SplitPaths& split,
                                      const std::string& generated,
                                      const std::string& system_generated,
                                      const data::UnseenTaskTypes& unseen,
                                      bool allow_seen_unseen) {
  FineTuneRun run;
  run.seed = seed;
  run.dir = run_dir;
  std::string train_path = split.train;
  if (!sys.train_data.is_identity()) {
    auto pairs = filter_train_pairs(read_pairs_tsv(split.train), sys.train_data, seed, generated,
                                    system_generated);
    if (!allow_seen_unseen) {
      data::check_unseen_stay_unseen(pairs, unseen.types, sys.source, kUnseenHint);
    }
    train_path = (run_dir / "train.tsv").string();
    run.train_tsv = format_pairs_tsv(pairs);
  } else if (!allow_seen_unseen) {
    data::check_unseen_stay_unseen(read_pairs_tsv(split.train), unseen.types,
                                      sys.source + " (training split " + split.train + ")",
                                      kUnseenHint);
  }
  run.overrides = sys.set;
  run.overrides.push_back("model.init=" + model_dir);
  if (!sys.architecture.empty()) run.overrides.push_back("model.tokenizer=");
  run.overrides.push_back("data.train=" + train_path);
  run.overrides.push_back("data.val=" + split.val);
  run.overrides.push_back("data.test=");
  run.overrides.push_back(fmt::format("train.seed={}", seed));
  run.overrides.push_back("output_dir=" + (run_dir / "train").string());
  if (sys.max_length > 0) {
    run.overrides.push_back(fmt::format("model.max_length={}", sys.max_length));
  }
  // The config as the training will read it; train.tsv by the content it is about to have.
  std::map<std::string, std::string> known;
  if (!run.train_tsv.empty()) known[train_path] = "sha256:" + sha256_hex(run.train_tsv);
  run.fingerprint = planned_training_fingerprint(sys.recipe, run.overrides, known);
  return run;
}

// Whether a run folder holds a training, finished or interrupted.
static bool has_training(const fs::path& run_dir) {
  return training_finished(run_dir) || fs::exists(run_dir / "train" / "train_log.jsonl");
}

// Puts a planned run's folder in order before it trains: a run made again loses its old
// training; the training data and the fingerprint are written first, so that an interrupted
// training is recognised (or refused) by the next run.
static void prepare_run_folder(const FineTuneRun& run) {
  if (run.reuse == Reuse::kReuse) return;
  if (run.reuse == Reuse::kRebuild) {
    fs::remove_all(run.dir / "train");
    for (const char* f : {"timing.json", "train.log"}) fs::remove(run.dir / f);
  }
  fs::create_directories(run.dir);
  if (!run.train_tsv.empty()) write_file_atomic(run.dir / "train.tsv", run.train_tsv);
  write_fingerprint(run.dir / "fingerprint.json", run.fingerprint);
}

// Trains one planned fine-tune run, resumes its interrupted training or reuses its finished one,
// announcing which on stderr ("experiment: Ours seed 1 (2 of 3): training").
template <typename StopMessage>
static void train_or_reuse(const SystemConfig& sys,
                           const FineTuneRun& run,
                           const train::TrainConfig& tc,
                           const std::string& command,
                           const StopMessage& stop_message) {
  const std::string which =
      fmt::format("{} seed {} ({} of {})", sys.name, run.seed, run.index, run.count);
  if (training_finished(run.dir)) {
    status("experiment: {}: reusing finished training in {}\n", which,
           (run.dir / "train").string());
    return;
  }
  train::RunOptions ro;
  ro.resume = fs::exists(run.dir / "train" / "train_log.jsonl");
  ro.force = true;  // runs/ belongs to the experiment, whose folder was claimed
  ro.command = command;
  status("experiment: {}: {}\n", which,
         ro.resume ? "resuming its interrupted training" : "training");
  const auto start = std::chrono::steady_clock::now();
  try {
    train::run_training(tc, ro);
  } catch (const Interrupted& e) {
    // The training stopped at a complete checkpoint; the experiment, not `cohex train
    // --resume`, continues it.
    throw Interrupted(e.signal(),
                      stop_message(e.signal(), " during the training of " + which +
                                                   " (stopped at a complete checkpoint)"));
  }
  write_run_timing(run.dir,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                   ro.resume);
}

namespace {

// One run of the experiment: what run_experiment's steps settle, in order, and the later steps
// read.
struct ExperimentRun {
  ExperimentRun(const ExperimentConfig& given_config, const ExperimentRunOptions& run_options)
      : given(given_config), config(given_config), options(run_options) {}

  const ExperimentConfig& given;           // as the file has it
  ExperimentConfig config;                 // with --init and --set applied
  const ExperimentRunOptions& options;     // the command line's
  std::vector<std::string> init_replaced;  // the systems --init starts from its folder
  std::string models_dir;
  std::vector<long long> seeds;
  fs::path out_dir;
  OutputDirRule out_rule;
  data::UnseenTaskTypes unseen;  // Table IV's task types
  std::vector<bool> runnable;       // per system: its checkpoint (or fallback) is there
  ReuseContext ctx;
  SplitPaths split;
  std::string generated;                      // the experiment's generated dataset ("" = none)
  std::vector<std::string> system_generated;  // per system: its own generated dataset
  std::vector<std::string> novel_reference;   // the files `novel` excludes the pairs of
  std::vector<FineTuneRun> planned;           // every fine-tune run, planned before any trains
  std::string continue_hint;                  // how to continue after an interruption

  bool replaced_by_init(const SystemConfig& s) const {
    return std::find(init_replaced.begin(), init_replaced.end(), s.name) != init_replaced.end();
  }

  std::string stop_message(int sig, const std::string& what) const {
    return fmt::format("{}: experiment {} interrupted{}; {}", signal_name(sig), config.name, what,
                       continue_hint);
  }

  // The model a system's fine-tuning starts from: its checkpoint, or a from-scratch model folder
  // for its architecture (made once).
  std::string fine_tune_start(const SystemConfig& sys) const {
    return sys.architecture.empty() ? system_model_dir(sys, models_dir)
                                    : prepare_scratch_model(config, sys.architecture, split.train,
                                                            generated, out_dir, ctx);
  }

  const FineTuneRun* planned_run(size_t system, long long seed) const {
    for (const FineTuneRun& run : planned) {
      if (run.system == system && run.seed == seed) return &run;
    }
    return nullptr;
  }
};

// The command line's overrides (--init, --set, --models-dir, --seeds, --out), the output-folder
// rule (core/output_dir.h) and Table IV's task types, all settled before anything runs (a dry
// run too).
void settle_run(ExperimentRun* run) {
  const ExperimentRunOptions& options = run->options;
  ExperimentConfig& config = run->config;
  // --init: the same systems from another starting checkpoint, said in every table.
  run->init_replaced = apply_init_override(&config, options.init);
  // --set: after each fine-tuned system's own "set", so that the fingerprints and results.json
  // hold the values the runs trained with.
  for (SystemConfig& s : config.systems) {
    if (s.mode == SystemMode::kFineTune) {
      s.set.insert(s.set.end(), options.set.begin(), options.set.end());
    }
  }
  run->models_dir = options.models_dir.empty() ? config.models_dir : options.models_dir;
  run->seeds = options.seeds.empty() ? config.seeds : options.seeds;
  run->out_dir = !options.output_dir.empty()  ? fs::path(options.output_dir)
                 : !config.output_dir.empty() ? fs::path(config.output_dir)
                                              : fs::path("experiments") / config.name;
  // The experiment fills its folder in place and reuses finished runs, so "ours" means continue.
  run->out_rule.command = "experiment";
  run->out_rule.force = options.force;
  run->out_rule.inputs = {options.config_path, config.data.split_dir, config.data.rf,
                          config.data.cf, run->models_dir};
  check_output_dir(run->out_dir, run->out_rule);
  // Table IV's task types: the split's own (those its test split holds out).
  run->unseen = experiment_unseen_task_types(config);
}

// One system as results.json's "config" records it.
OrderedJson system_config_json(const ExperimentRun& run, const SystemConfig& s) {
  return {{"name", s.name},
          {"hub_id", s.hub_id},
          {"model", system_model_dir(s, run.models_dir)},
          {"init_override", run.replaced_by_init(s)},
          {"architecture", s.architecture},
          {"mode", mode_name(s.mode)},
          {"fallback", s.fallback},
          {"recipe", s.recipe},
          {"set", s.set},
          {"max_length", s.max_length},
          {"train_data",
           {{"exclude", exclusion_name(s.train_data.exclude)},
            {"families", s.train_data.families},
            {"fraction", s.train_data.fraction},
            {"add", s.train_data.add},
            {"add_generated", s.train_data.add_generated},
            {"generate", generated_config_json(s.train_data.generate)}}},
          {"source", s.source}};
}

// The resolved experiment config (results.json's and run_info.json's "config").
Json resolved_config_json(const ExperimentRun& run) {
  const ExperimentConfig& config = run.config;
  OrderedJson cfg;
  cfg["models_dir"] = run.models_dir;
  cfg["seeds"] = run.seeds;
  cfg["data"] = {{"split_dir", config.data.split_dir},
                 {"rf", config.data.rf},
                 {"cf", config.data.cf},
                 {"split_seed", config.data.split_seed}};
  cfg["generate"] = generated_config_json(config.generate);
  cfg["vocabulary"] = {{"size", config.vocabulary.size}};
  cfg["data"]["unseen_task_types"] = run.unseen.types;
  cfg["data"]["unseen_task_types_from"] = run.unseen.source;
  cfg["set"] = run.options.set;
  cfg["systems"] = OrderedJson::array();
  for (const auto& s : config.systems) cfg["systems"].push_back(system_config_json(run, s));
  return Json::parse(cfg.dump());
}

// Why a model system cannot run ("" = it can): its checkpoint folder must hold a config.json.
// UserError for an architecture file that is not there.
std::string model_skip_reason(const ExperimentRun& run, const SystemConfig& s) {
  const std::string dir = system_model_dir(s, run.models_dir);
  if (!s.architecture.empty()) {
    if (!fs::exists(dir)) throw UserError(s.source + ": architecture file not found: " + dir);
    return "";
  }
  if (fs::exists(fs::path(dir) / "config.json")) return "";
  // A folder that exists without config.json is an incomplete download, not a missing one.
  return fmt::format("{}: download {} into {}/ (e.g. `git clone https://huggingface.co/{} {}`)",
                     fs::is_directory(dir) ? fmt::format("{}/ has no config.json (not a complete "
                                                         "Hugging Face model folder)",
                                                         dir)
                                           : std::string("checkpoint not found"),
                     s.hub_id.empty() ? "the model" : s.hub_id, dir, s.hub_id, dir);
}

// Which systems can run, each announced on stderr; a skipped one's result says why and what to
// download where.
void resolve_systems(ExperimentRun* run, ExperimentSummary* summary) {
  const ExperimentConfig& config = run->config;
  for (const auto& s : config.systems) {
    SystemResult r;
    r.name = s.name;
    r.mode = s.mode;
    r.hub_id = s.hub_id;
    if (run->replaced_by_init(s)) {
      r.init = s.model;
      const auto& own = run->given.systems[&s - config.systems.data()];
      r.notes.push_back(fmt::format("{}: started from {} (--init) instead of {}", s.name, s.model,
                                    own.hub_id.empty() ? own.model : own.hub_id));
    }
    if (s.mode == SystemMode::kHybrid) {
      // As runnable as its fallback (listed before: load_experiment_config checks).
      for (size_t j = 0; j < run->runnable.size(); ++j) {
        if (config.systems[j].name != s.fallback || run->runnable[j]) continue;
        r.skipped = true;
        r.skip_reason = "its fallback system " + s.fallback + " is skipped";
      }
    } else if (!uses_rule_checker(s.mode)) {
      // A rules system has nothing to download: the rule checker reads the test pairs.
      r.skip_reason = model_skip_reason(*run, s);
      r.skipped = !r.skip_reason.empty();
    }
    run->runnable.push_back(!r.skipped);
    summary->systems.push_back(std::move(r));
  }
  for (const auto& s : summary->systems) {
    status("experiment {}: {:<40} {}\n", config.name, s.name,
           s.skipped ? "SKIPPED — " + s.skip_reason : std::string(mode_name(s.mode)));
  }
}

// What must hold before anything runs, a dry run included: no generator that could draw an
// unseen task type (Table IV scores task types no training pair has), readable inputs, and a
// split whose training file holds no Table IV task type (it would report seen tasks as unseen).
void check_before_running(const ExperimentRun& run) {
  const ExperimentConfig& config = run.config;
  const ExperimentRunOptions& options = run.options;
  if (!config.generate.config.empty()) {
    bool used = false;
    for (const auto& s : config.systems) used |= s.train_data.add_generated;
    if (used) {
      check_generator_keeps_unseen_out(config.generate.config, run.unseen.types, "generate");
    }
  }
  for (const auto& s : config.systems) {
    if (!s.train_data.generate.config.empty()) {
      check_generator_keeps_unseen_out(s.train_data.generate.config, run.unseen.types,
                                       s.source + ": train_data.generate");
    }
  }
  check_experiment_inputs(config, run.runnable, options.config_path);
  if (!config.data.split_dir.empty() && !options.allow_seen_unseen) {
    const fs::path train = fs::path(resolve_data_path(config.data.split_dir, "")) / "train.csv";
    if (fs::is_regular_file(train)) {
      data::check_unseen_stay_unseen(
          read_pairs_tsv(train.string()), run.unseen.types,
          options.config_path + ": data.split_dir " + train.string(),
          fmt::format("Table IV's task types are {}; {}", run.unseen.source, kUnseenHint) +
              ", or pass --allow-seen-unseen (diagnostics)");
    }
  }
}

// The split and the generated datasets, made (or reused) in the claimed output folder, and the
// test pairs read into the summary.
void prepare_data(ExperimentRun* run, ExperimentSummary* summary) {
  const ExperimentConfig& config = run->config;
  const bool report_only = run->options.report_only;
  claim_output_dir(run->out_dir, run->out_rule);
  run->split = prepare_split(config, run->unseen.types, run->out_dir, run->ctx);
  // --report-only generates nothing: a dataset that is not there yet leaves its runs unfinished.
  run->generated = prepare_generated(config.generate, run->out_dir / "data" / "generated.json",
                                     run->ctx, report_only);
  for (size_t i = 0; i < config.systems.size(); ++i) {
    const SystemConfig& sys = config.systems[i];
    if (!run->runnable[i] || sys.train_data.generate.config.empty()) continue;
    run->system_generated[i] = prepare_generated(
        sys.train_data.generate, run->out_dir / "data" / ("generated-" + slug(sys.name) + ".json"),
        run->ctx, report_only);
  }
  summary->test_source = run->split.test;
  summary->paper_split = eval::is_paper_test_split(run->split.test);
  summary->test = read_pairs_tsv(run->split.test);
  // `novel`: the test pairs that no system can have trained on, one subset for every system so
  // that rows compare: not in the split's train file, the generated data or any added file
  // (before filtering, a superset of every system's training pairs).
  std::vector<std::string>& novel = run->novel_reference;
  novel.push_back(run->split.train);
  if (!run->generated.empty()) novel.push_back(run->generated);
  for (const std::string& g : run->system_generated) {
    if (!g.empty()) novel.push_back(g);
  }
  for (const auto& sys : config.systems) {
    for (const auto& a : sys.train_data.add) {
      if (std::find(novel.begin(), novel.end(), a) == novel.end()) novel.push_back(a);
    }
  }
}

// Every fine-tune run, planned and checked against what its folder holds before any trains; then
// each run's folder put in order.
void plan_fine_tune_runs(ExperimentRun* run) {
  const ExperimentConfig& config = run->config;
  const ExperimentRunOptions& options = run->options;
  const std::vector<long long>& seeds = run->seeds;
  for (size_t i = 0; i < config.systems.size(); ++i) {
    const SystemConfig& sys = config.systems[i];
    if (!run->runnable[i] || sys.mode != SystemMode::kFineTune) continue;
    std::string model_dir;
    for (size_t k = 0; k < seeds.size(); ++k) {
      const fs::path run_dir = system_run_dir(run->out_dir, sys, seeds[k]);
      // --report-only: an unfinished seed is named in the notes; nothing is written for it.
      if (options.report_only && !training_finished(run_dir)) continue;
      if (model_dir.empty()) model_dir = run->fine_tune_start(sys);
      FineTuneRun planned =
          plan_fine_tune_run(sys, seeds[k], run_dir, model_dir, run->split, run->generated,
                             run->system_generated[i], run->unseen, options.allow_seen_unseen);
      planned.system = i;
      planned.index = k + 1;
      planned.count = seeds.size();
      planned.reuse = check_reuse(
          reusable(run_dir / "fingerprint.json", has_training(run_dir),
                   fmt::format("{} seed {} ({})", sys.name, seeds[k], run_dir.string()), run->ctx),
          planned.fingerprint, run->ctx.retrain);
      run->planned.push_back(std::move(planned));
    }
  }
  for (const FineTuneRun& planned : run->planned) prepare_run_folder(planned);
}

// --jobs N (N > 1): every fine-tune training not yet finished runs first, N at once, each a
// `cohex train` process (pipeline/train_jobs.h); evaluate_system then finds them finished and
// evaluates them in turn, as it does a rerun's.
void train_in_jobs(const ExperimentRun& run) {
  std::vector<TrainJob> jobs;
  for (const FineTuneRun& planned : run.planned) {
    if (training_finished(planned.dir)) continue;
    const SystemConfig& sys = run.config.systems[planned.system];
    TrainJob job;
    job.name = fmt::format("{} seed {}", sys.name, planned.seed);
    job.recipe = sys.recipe;
    job.overrides = planned.overrides;
    // A bad recipe or --set value fails here, before any job starts.
    train::load_train_config(sys.recipe, job.overrides);
    job.run_dir = planned.dir;
    job.resume = fs::exists(planned.dir / "train" / "train_log.jsonl");
    jobs.push_back(std::move(job));
  }
  const ExperimentRunOptions& options = run.options;
  train_side_by_side(jobs, options.jobs, threads_per_job(options.jobs),
                     options.executable.empty() ? self_executable() : options.executable,
                     run.continue_hint);
}

// --report-only: the fine-tune seeds whose training has not finished are named in the notes;
// true when none has (the system is then skipped).
bool note_unfinished_seeds(const ExperimentRun& run, size_t i, SystemResult* result) {
  std::vector<long long> unfinished;
  for (long long seed : run.seeds) {
    if (!run.planned_run(i, seed)) unfinished.push_back(seed);
  }
  if (!unfinished.empty()) {
    result->notes.push_back(fmt::format(
        "{}: seed(s) {} not finished yet (reported with --report-only; run the experiment "
        "again to finish them)",
        run.config.systems[i].name, fmt::join(unfinished, ", ")));
  }
  if (unfinished.size() < run.seeds.size()) return false;
  result->skipped = true;
  result->skip_reason = "no finished training yet (--report-only)";
  return true;
}

// One seed of a model system: trained first when it is a planned fine-tune run (or its finished
// training reused), then scored on the test split.
RunResult evaluate_model_run(const ExperimentRun& run,
                             const SystemConfig& sys,
                             const FineTuneRun* planned,
                             const std::string& model_dir,
                             long long seed,
                             const std::vector<PairRecord>& test) {
  const fs::path run_dir = system_run_dir(run.out_dir, sys, seed);
  fs::create_directories(run_dir);
  std::string eval_model = model_dir;
  int eval_max_length = sys.max_length > 0 ? sys.max_length : 512;
  if (!planned) {
    status("experiment: {} ({}): evaluating {}\n", sys.name, mode_name(sys.mode), model_dir);
  } else {
    const train::TrainConfig tc = train::load_train_config(sys.recipe, planned->overrides);
    eval_max_length = tc.model.max_length;
    train_or_reuse(sys, *planned, tc, run.options.command,
                   [&](int sig, const std::string& what) { return run.stop_message(sig, what); });
    eval_model = (run_dir / "train" / "best").string();
  }
  eval::EvalCommandOptions eo =
      test_eval_options(sys.name, run.split.test, run_dir, run.unseen.types, run.novel_reference);
  eo.model_dir = eval_model;
  eo.max_length = eval_max_length;
  RunResult r;
  r.seed = seed;
  r.eval = eval::run_eval(eo, run.options.command);
  r.predictions =
      eval::read_predictions_jsonl((run_dir / "eval" / "predictions.jsonl").string(), test);
  r.dir = run_dir.string();
  if (planned) r.fingerprint = planned->fingerprint;
  if (fs::is_regular_file(run_dir / "timing.json")) {
    const Json timing = read_json_file((run_dir / "timing.json").string());
    r.train_s = timing.value("train_s", -1.0);
  }
  return r;
}

// Runs system i (a runnable one) into summary->systems[i]: the rule checker, the hybrid over its
// fallback's runs, or the model's seeds (zero-shot: one run).
void evaluate_system(const ExperimentRun& run, size_t i, ExperimentSummary* summary) {
  const SystemConfig& sys = run.config.systems[i];
  SystemResult& result = summary->systems[i];
  const ExperimentRunOptions& options = run.options;
  if (sys.mode == SystemMode::kRules) {
    result.runs.push_back(run_rules_system(sys, run.split.test, summary->test, run.novel_reference,
                                           run.unseen.types, run.out_dir, options.command,
                                           &result.notes));
    return;
  }
  if (sys.mode == SystemMode::kHybrid) {
    const auto fallback =
        std::find_if(summary->systems.begin(), summary->systems.begin() + i,
                     [&](const SystemResult& r) { return r.name == sys.fallback; });
    run_hybrid_system(sys, *fallback, run.split.test, summary->test, run.novel_reference,
                      run.unseen.types, run.out_dir, options.command, &result);
    return;
  }
  const bool fine_tune = sys.mode == SystemMode::kFineTune;
  const std::vector<long long> sys_seeds = fine_tune ? run.seeds : std::vector<long long>{0};
  // Only the seeds whose training finished are evaluated; the others are named.
  if (options.report_only && fine_tune && note_unfinished_seeds(run, i, &result)) return;
  const std::string model_dir = fine_tune ? "" : run.fine_tune_start(sys);
  for (long long seed : sys_seeds) {
    if (const int sig = pending_interrupt()) {
      throw Interrupted(
          sig, run.stop_message(sig, " before " + sys.name + fmt::format(" seed {}", seed)));
    }
    const FineTuneRun* planned = fine_tune ? run.planned_run(i, seed) : nullptr;
    if (fine_tune && !planned) continue;  // --report-only: not finished
    result.runs.push_back(evaluate_model_run(run, sys, planned, model_dir, seed, summary->test));
  }
}

// results.md, results.json, run_info.json and report.html in the output folder.
void write_results(const ExperimentRun& run, const ExperimentSummary& summary) {
  const fs::path& out_dir = run.out_dir;
  write_file_atomic(out_dir / "results.md", results_markdown(summary));
  write_file_atomic(out_dir / "results.json", results_json(summary).dump(2) + "\n");
  write_run_info(out_dir.string(), run.options.command, summary.config, run.seeds.front());
  status("experiment: results in {}\n", (out_dir / "results.md").string());
  write_report_beside(out_dir, "experiment");  // report.html (pipeline/html_report.h)
}

}  // namespace

ExperimentSummary run_experiment(const ExperimentConfig& given_config,
                                 const ExperimentRunOptions& options) {
  ExperimentRun run(given_config, options);
  settle_run(&run);
  ExperimentSummary summary;
  summary.unseen = run.unseen;
  summary.name = run.config.name;
  summary.description = run.config.description;
  summary.bootstrap_samples = run.config.bootstrap_samples;
  summary.config = resolved_config_json(run);
  resolve_systems(&run, &summary);
  check_before_running(run);
  if (options.dry_run) return summary;

  // "cohex experiment ...", or "cohex recipe ..." when a recipe runs its fine-tuning stage here:
  // the command line that continues (or redoes) this run, for every piece of advice below.
  run.ctx.rerun = options.command.rfind("cohex ", 0) == 0 ? options.command : "cohex experiment";
  run.ctx.retrain = options.retrain;
  if (options.retrain && options.report_only) {
    throw UserError("--retrain with --report-only: --report-only trains nothing");
  }
  run.system_generated.assign(run.config.systems.size(), "");
  const bool any = std::find(run.runnable.begin(), run.runnable.end(), true) != run.runnable.end();
  if (any) prepare_data(&run, &summary);

  // SIGINT/SIGTERM: the training in progress stops after its step with a checkpoint; between
  // runs, the experiment stops before the next one. Either way a rerun continues.
  InterruptScope interrupts;
  run.continue_hint = fmt::format(
      "run the same command again to continue: `{}` (finished runs in {} are reused, an "
      "interrupted training resumes from its checkpoint)",
      run.ctx.rerun, run.out_dir.string());
  plan_fine_tune_runs(&run);
  if (options.jobs > 1 && !options.report_only) train_in_jobs(run);
  for (size_t i = 0; i < run.config.systems.size(); ++i) {
    if (run.runnable[i]) evaluate_system(run, i, &summary);
  }
  write_results(run, summary);
  return summary;
}

}  // namespace cohex::pipeline
