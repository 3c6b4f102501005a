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
#include "data/numpy_random.h"
#include "data/pairs.h"
#include "data/split.h"
#include "data/stats.h"
#include "data/unseen_tasks.h"
#include "eval/paper_numbers.h"
#include "eval/predictions_file.h"
#include "eval/run_eval.h"
#include "generator/generator.h"
#include "model/deberta_v3_vocab.h"
#include "pipeline/experiment_data.h"
#include "pipeline/html_report.h"
#include "pipeline/run_fingerprint.h"
#include "pipeline/train_jobs.h"
#include "rules/rule_checker.h"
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
    if (!runnable[i] || sys.mode != "fine-tune") continue;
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

// The "rules" row (issue 15, item 2): the rule checker's labels of the test pairs, the pairs it
// cannot read scored as N, and its coverage as a note.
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
    if ((s.mode != "zero-shot" && s.mode != "fine-tune") || !s.architecture.empty()) continue;
    s.model = dir;
    replaced.push_back(s.name);
  }
  return replaced;
}

// A system's run folder for `seed` (zero-shot systems have one run).
static fs::path system_run_dir(const fs::path& out_dir, const SystemConfig& sys, long long seed) {
  return out_dir / "runs" / slug(sys.name) /
         (sys.mode == "zero-shot" ? "zero-shot" : fmt::format("seed-{}", seed));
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

ExperimentSummary run_experiment(const ExperimentConfig& given_config,
                                 const ExperimentRunOptions& options) {
  // --init (issue 24): the same systems from another starting checkpoint, said in every table.
  ExperimentConfig config = given_config;
  const std::vector<std::string> init_replaced = apply_init_override(&config, options.init);
  // --set: after each fine-tuned system's own "set", so that the fingerprints and results.json
  // hold the values the runs trained with.
  for (SystemConfig& s : config.systems) {
    if (s.mode == "fine-tune") s.set.insert(s.set.end(), options.set.begin(), options.set.end());
  }
  auto replaced_by_init = [&](const SystemConfig& s) {
    return std::find(init_replaced.begin(), init_replaced.end(), s.name) != init_replaced.end();
  };
  const std::string models_dir =
      options.models_dir.empty() ? config.models_dir : options.models_dir;
  const std::vector<long long> seeds = options.seeds.empty() ? config.seeds : options.seeds;
  const fs::path out_dir = !options.output_dir.empty()  ? fs::path(options.output_dir)
                           : !config.output_dir.empty() ? fs::path(config.output_dir)
                                                        : fs::path("experiments") / config.name;

  // The output-folder rule (core/output_dir.h), checked before anything runs (a dry run too).
  // The experiment fills its folder in place and reuses finished runs, so "ours" means continue.
  OutputDirRule out_rule;
  out_rule.command = "experiment";
  out_rule.force = options.force;
  out_rule.inputs = {options.config_path, config.data.split_dir, config.data.rf, config.data.cf,
                     models_dir};
  check_output_dir(out_dir, out_rule);

  // Table IV's task types: the split's own (issue 25), decided before anything runs.
  const data::UnseenTaskTypes unseen = experiment_unseen_task_types(config);
  ExperimentSummary summary;
  summary.unseen = unseen;
  summary.name = config.name;
  summary.description = config.description;
  summary.bootstrap_samples = config.bootstrap_samples;
  OrderedJson cfg;
  cfg["models_dir"] = models_dir;
  cfg["seeds"] = seeds;
  cfg["data"] = {{"split_dir", config.data.split_dir},
                 {"rf", config.data.rf},
                 {"cf", config.data.cf},
                 {"split_seed", config.data.split_seed}};
  cfg["generate"] = generated_config_json(config.generate);
  cfg["vocabulary"] = {{"size", config.vocabulary.size}};
  cfg["data"]["unseen_task_types"] = unseen.types;
  cfg["data"]["unseen_task_types_from"] = unseen.source;
  cfg["set"] = options.set;
  cfg["systems"] = OrderedJson::array();
  for (const auto& s : config.systems) {
    cfg["systems"].push_back({{"name", s.name},
                              {"hub_id", s.hub_id},
                              {"model", system_model_dir(s, models_dir)},
                              {"init_override", replaced_by_init(s)},
                              {"architecture", s.architecture},
                              {"mode", s.mode},
                              {"fallback", s.fallback},
                              {"recipe", s.recipe},
                              {"set", s.set},
                              {"max_length", s.max_length},
                              {"train_data",
                               {{"exclude", s.train_data.exclude},
                                {"families", s.train_data.families},
                                {"fraction", s.train_data.fraction},
                                {"add", s.train_data.add},
                                {"add_generated", s.train_data.add_generated},
                                {"generate", generated_config_json(s.train_data.generate)}}},
                              {"source", s.source}});
  }
  summary.config = Json::parse(cfg.dump());

  // Which systems can run: their checkpoint folder must hold a config.json.
  std::vector<bool> runnable;
  for (const auto& s : config.systems) {
    SystemResult r;
    r.name = s.name;
    r.mode = s.mode;
    r.hub_id = s.hub_id;
    if (replaced_by_init(s)) {
      r.init = s.model;
      const auto& own = given_config.systems[&s - config.systems.data()];
      r.notes.push_back(fmt::format("{}: started from {} (--init) instead of {}", s.name, s.model,
                                    own.hub_id.empty() ? own.model : own.hub_id));
    }
    const bool no_model = s.mode == "rules" || s.mode == "hybrid";
    const std::string dir = no_model ? "" : system_model_dir(s, models_dir);
    if (s.mode == "hybrid") {
      // As runnable as its fallback (listed before: load_experiment_config checks).
      for (size_t j = 0; j < runnable.size(); ++j) {
        if (config.systems[j].name != s.fallback || runnable[j]) continue;
        r.skipped = true;
        r.skip_reason = "its fallback system " + s.fallback + " is skipped";
      }
    } else if (no_model) {
      // Nothing to download: the rule checker reads the test pairs.
    } else if (!s.architecture.empty()) {
      if (!fs::exists(dir)) throw UserError(s.source + ": architecture file not found: " + dir);
    } else if (!fs::exists(fs::path(dir) / "config.json")) {
      r.skipped = true;
      // A folder that exists without config.json is an incomplete download, not a missing one.
      r.skip_reason = fmt::format(
          "{}: download {} into {}/ (e.g. `git clone https://huggingface.co/{} {}`)",
          fs::is_directory(dir) ? fmt::format("{}/ has no config.json (not a complete Hugging "
                                              "Face model folder)",
                                              dir)
                                : std::string("checkpoint not found"),
          s.hub_id.empty() ? "the model" : s.hub_id, dir, s.hub_id, dir);
    }
    runnable.push_back(!r.skipped);
    summary.systems.push_back(std::move(r));
  }
  for (const auto& s : summary.systems) {
    status("experiment {}: {:<40} {}\n", config.name, s.name,
           s.skipped ? "SKIPPED — " + s.skip_reason : s.mode);
  }
  // Unseen task types stay unseen (issue 15, item 4): refuse a generator that could draw one
  // before anything runs, a dry run included.
  if (!config.generate.config.empty()) {
    bool used = false;
    for (const auto& s : config.systems) used |= s.train_data.add_generated;
    if (used) {
      check_generator_keeps_unseen_out(config.generate.config, unseen.types, "generate");
    }
  }
  for (const auto& s : config.systems) {
    if (!s.train_data.generate.config.empty()) {
      check_generator_keeps_unseen_out(s.train_data.generate.config, unseen.types,
                                       s.source + ": train_data.generate");
    }
  }
  check_experiment_inputs(config, runnable, options.config_path);
  // A split whose training file holds a Table IV task type would report seen tasks as unseen.
  if (!config.data.split_dir.empty() && !options.allow_seen_unseen) {
    const fs::path train = fs::path(resolve_data_path(config.data.split_dir, "")) / "train.csv";
    if (fs::is_regular_file(train)) {
      data::check_unseen_stay_unseen(
          read_pairs_tsv(train.string()), unseen.types,
          options.config_path + ": data.split_dir " + train.string(),
          fmt::format("Table IV's task types are {}; {}", unseen.source, kUnseenHint) +
              ", or pass --allow-seen-unseen (diagnostics)");
    }
  }
  if (options.dry_run) return summary;

  bool any = false;
  for (bool r : runnable) any |= r;
  // "cohex experiment ...", or "cohex recipe ..." when a recipe runs its fine-tuning stage here:
  // the command line that continues (or redoes) this run, for every piece of advice below.
  ReuseContext ctx;
  ctx.rerun = options.command.rfind("cohex ", 0) == 0 ? options.command : "cohex experiment";
  ctx.retrain = options.retrain;
  if (options.retrain && options.report_only) {
    throw UserError("--retrain with --report-only: --report-only trains nothing");
  }
  SplitPaths split;
  std::string generated;
  std::vector<std::string> system_generated(config.systems.size());
  std::vector<std::string> novel_reference;
  if (any) {
    claim_output_dir(out_dir, out_rule);
    split = prepare_split(config, unseen.types, out_dir, ctx);
    // --report-only generates nothing: a dataset that is not there yet leaves its runs unfinished.
    generated = prepare_generated(config.generate, out_dir / "data" / "generated.json", ctx,
                                  options.report_only);
    for (size_t i = 0; i < config.systems.size(); ++i) {
      const SystemConfig& sys = config.systems[i];
      if (!runnable[i] || sys.train_data.generate.config.empty()) continue;
      system_generated[i] = prepare_generated(
          sys.train_data.generate, out_dir / "data" / ("generated-" + slug(sys.name) + ".json"),
          ctx, options.report_only);
    }
    summary.test_source = split.test;
    summary.paper_split = eval::is_paper_test_split(split.test);
    summary.test = read_pairs_tsv(split.test);
    // `novel` (issue 15): the test pairs that no system can have trained on, one subset for
    // every system so that rows compare: not in the split's train file, the generated data or
    // any added file (before filtering, a superset of every system's training pairs).
    novel_reference.push_back(split.train);
    if (!generated.empty()) novel_reference.push_back(generated);
    for (const std::string& g : system_generated) {
      if (!g.empty()) novel_reference.push_back(g);
    }
    for (const auto& sys : config.systems) {
      for (const auto& a : sys.train_data.add) {
        if (std::find(novel_reference.begin(), novel_reference.end(), a) == novel_reference.end())
          novel_reference.push_back(a);
      }
    }
  }

  // SIGINT/SIGTERM: the training in progress stops after its step with a checkpoint; between
  // runs, the experiment stops before the next one. Either way a rerun continues.
  InterruptScope interrupts;
  const std::string continue_hint = fmt::format(
      "run the same command again to continue: `{}` (finished runs in {} are reused, an "
      "interrupted training resumes from its checkpoint)",
      ctx.rerun, out_dir.string());
  const auto stop_message = [&](int sig, const std::string& what) {
    return fmt::format("{}: experiment {} interrupted{}; {}", signal_name(sig), config.name, what,
                       continue_hint);
  };
  // The model a system's fine-tuning starts from: its checkpoint, or a from-scratch model folder
  // for its architecture (made once).
  const auto fine_tune_start = [&](const SystemConfig& sys) {
    return sys.architecture.empty() ? system_model_dir(sys, models_dir)
                                    : prepare_scratch_model(config, sys.architecture, split.train,
                                                            generated, out_dir, ctx);
  };
  // Every fine-tune run, planned and checked against what its folder holds before any trains.
  std::vector<FineTuneRun> planned;
  for (size_t i = 0; i < config.systems.size(); ++i) {
    const SystemConfig& sys = config.systems[i];
    if (!runnable[i] || sys.mode != "fine-tune") continue;
    std::string model_dir;
    for (size_t k = 0; k < seeds.size(); ++k) {
      const fs::path run_dir = system_run_dir(out_dir, sys, seeds[k]);
      // --report-only: an unfinished seed is named in the notes; nothing is written for it.
      if (options.report_only && !training_finished(run_dir)) continue;
      if (model_dir.empty()) model_dir = fine_tune_start(sys);
      FineTuneRun run = plan_fine_tune_run(sys, seeds[k], run_dir, model_dir, split, generated,
                                           system_generated[i], unseen, options.allow_seen_unseen);
      run.system = i;
      run.index = k + 1;
      run.count = seeds.size();
      run.reuse = check_reuse(
          reusable(run_dir / "fingerprint.json", has_training(run_dir),
                   fmt::format("{} seed {} ({})", sys.name, seeds[k], run_dir.string()), ctx),
          run.fingerprint, ctx.retrain);
      planned.push_back(std::move(run));
    }
  }
  for (const FineTuneRun& run : planned) prepare_run_folder(run);
  const auto planned_run = [&](size_t system, long long seed) -> const FineTuneRun* {
    for (const FineTuneRun& run : planned) {
      if (run.system == system && run.seed == seed) return &run;
    }
    return nullptr;
  };
  // --jobs N (N > 1): every fine-tune training not yet finished runs first, N at once, each a
  // `cohex train` process (pipeline/train_jobs.h); the loop below then finds them finished and
  // evaluates them in turn, as it does a rerun's.
  if (options.jobs > 1 && !options.report_only) {
    std::vector<TrainJob> jobs;
    for (const FineTuneRun& run : planned) {
      if (training_finished(run.dir)) continue;
      const SystemConfig& sys = config.systems[run.system];
      TrainJob job;
      job.name = fmt::format("{} seed {}", sys.name, run.seed);
      job.recipe = sys.recipe;
      job.overrides = run.overrides;
      // A bad recipe or --set value fails here, before any job starts.
      train::load_train_config(sys.recipe, job.overrides);
      job.run_dir = run.dir;
      job.resume = fs::exists(run.dir / "train" / "train_log.jsonl");
      jobs.push_back(std::move(job));
    }
    train_side_by_side(jobs, options.jobs, threads_per_job(options.jobs),
                       options.executable.empty() ? self_executable() : options.executable,
                       continue_hint);
  }
  for (size_t i = 0; i < config.systems.size(); ++i) {
    if (!runnable[i]) continue;
    const SystemConfig& sys = config.systems[i];
    SystemResult& result = summary.systems[i];
    if (sys.mode == "rules") {
      result.runs.push_back(run_rules_system(sys, split.test, summary.test, novel_reference,
                                             unseen.types, out_dir, options.command,
                                             &result.notes));
      continue;
    }
    if (sys.mode == "hybrid") {
      const auto fallback =
          std::find_if(summary.systems.begin(), summary.systems.begin() + i,
                       [&](const SystemResult& r) { return r.name == sys.fallback; });
      run_hybrid_system(sys, *fallback, split.test, summary.test, novel_reference, unseen.types,
                        out_dir, options.command, &result);
      continue;
    }
    const std::vector<long long> sys_seeds =
        sys.mode == "zero-shot" ? std::vector<long long>{0} : seeds;
    if (options.report_only && sys.mode == "fine-tune") {
      // Only the seeds whose training finished are evaluated; the others are named.
      std::vector<long long> unfinished;
      for (long long seed : sys_seeds) {
        if (!planned_run(i, seed)) unfinished.push_back(seed);
      }
      if (!unfinished.empty()) {
        result.notes.push_back(fmt::format(
            "{}: seed(s) {} not finished yet (reported with --report-only; run the experiment "
            "again to finish them)",
            sys.name, fmt::join(unfinished, ", ")));
      }
      if (unfinished.size() == sys_seeds.size()) {
        result.skipped = true;
        result.skip_reason = "no finished training yet (--report-only)";
        continue;
      }
    }
    const std::string model_dir = sys.mode == "zero-shot" ? fine_tune_start(sys) : "";
    for (long long seed : sys_seeds) {
      if (const int sig = pending_interrupt()) {
        throw Interrupted(sig,
                          stop_message(sig, " before " + sys.name + fmt::format(" seed {}", seed)));
      }
      const fs::path run_dir = system_run_dir(out_dir, sys, seed);
      const FineTuneRun* run = sys.mode == "fine-tune" ? planned_run(i, seed) : nullptr;
      if (sys.mode == "fine-tune" && !run) continue;  // --report-only: not finished
      fs::create_directories(run_dir);
      std::string eval_model = model_dir;
      int eval_max_length = sys.max_length > 0 ? sys.max_length : 512;
      if (!run) status("experiment: {} ({}): evaluating {}\n", sys.name, sys.mode, model_dir);
      if (run) {
        const train::TrainConfig tc = train::load_train_config(sys.recipe, run->overrides);
        eval_max_length = tc.model.max_length;
        train_or_reuse(sys, *run, tc, options.command, stop_message);
        eval_model = (run_dir / "train" / "best").string();
      }
      eval::EvalCommandOptions eo =
          test_eval_options(sys.name, split.test, run_dir, unseen.types, novel_reference);
      eo.model_dir = eval_model;
      eo.max_length = eval_max_length;
      RunResult r;
      r.seed = seed;
      r.eval = eval::run_eval(eo, options.command);
      r.predictions = eval::read_predictions_jsonl(
          (run_dir / "eval" / "predictions.jsonl").string(), summary.test);
      r.dir = run_dir.string();
      if (run) r.fingerprint = run->fingerprint;
      if (fs::is_regular_file(run_dir / "timing.json")) {
        const Json timing = read_json_file((run_dir / "timing.json").string());
        r.train_s = timing.value("train_s", -1.0);
      }
      result.runs.push_back(std::move(r));
    }
  }

  write_file_atomic(out_dir / "results.md", results_markdown(summary));
  write_file_atomic(out_dir / "results.json", results_json(summary).dump(2) + "\n");
  write_run_info(out_dir.string(), options.command, summary.config, seeds.front());
  status("experiment: results in {}\n", (out_dir / "results.md").string());
  write_report_beside(out_dir, "experiment");  // report.html (issue 20)
  return summary;
}

}  // namespace cohex::pipeline
