#include "pipeline/recipe.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>

#include "core/error.h"
#include "core/file_util.h"
#include "core/job_pool.h"
#include "core/nli_corpus.h"
#include "core/output_dir.h"
#include "core/paths.h"
#include "core/progress.h"
#include "core/run_info.h"
#include "core/sha256.h"
#include "generator/generator.h"
#include "data/pairs.h"
#include "data/unseen_tasks.h"
#include "eval/report.h"
#include "pipeline/experiment.h"
#include "pipeline/run_fingerprint.h"
#include "train/corpus.h"
#include "train/data.h"
#include "train/options.h"
#include "train/pretrain.h"
#include "train/trainer.h"

namespace cohex::pipeline {
namespace fs = std::filesystem;

namespace {

std::string quoted_list(const std::vector<std::string>& items) { return Json(items).dump(); }

Json recipe_json(const RecipeConfig& c) {
  Json j;
  j["name"] = c.name;
  j["description"] = c.description;
  j["split_dir"] = c.split_dir;
  j["generate"] = generated_config_json(c.generate);
  j["vocab_size"] = c.vocab_size;
  j["architecture"] = c.architecture;
  j["pretrain"] = c.pretrain;
  j["coherence"] = c.coherence;
  j["finetune"] = c.finetune;
  j["coherence_set"] = c.coherence_set;
  j["finetune_set"] = c.finetune_set;
  j["nli_corpora"] = c.nli_corpora;
  j["nli_max_pairs"] = c.nli_max_pairs;
  j["max_length"] = c.max_length;
  j["seeds"] = c.seeds;
  j["jobs"] = c.jobs;
  j["unseen_task_types"] = c.unseen_task_types ? Json(*c.unseen_task_types) : Json(nullptr);
  j["bootstrap_samples"] = c.bootstrap_samples;
  j["hybrid_row"] = c.hybrid_row;
  j["hybrid_free_text"] = c.hybrid_free_text;
  j["output_dir"] = c.output_dir;
  return j;
}

int recipe_jobs(const RecipeConfig& c, const RecipeRunOptions& o) {
  return o.jobs > 0 ? o.jobs : c.jobs;
}

}  // namespace

RecipeConfig load_recipe_config(const std::string& path) {
  const Json doc = read_json_file(path);
  const std::string dir = fs::path(path).parent_path().string();
  RecipeConfig c;
  c.source = path;
  JsonFields f(doc, path);
  f.require("name", &c.name);
  f.get("description", &c.description);
  f.get("split_dir", &c.split_dir);
  parse_generated_config(f.object("generate"), path + ": generate", dir, &c.generate);
  f.get("vocab_size", &c.vocab_size);
  f.require("architecture", &c.architecture);
  f.get("pretrain", &c.pretrain);
  f.get("coherence", &c.coherence);
  f.require("finetune", &c.finetune);
  f.get("coherence_set", &c.coherence_set);
  f.get("finetune_set", &c.finetune_set);
  f.get("nli_corpora", &c.nli_corpora);
  f.get("nli_max_pairs", &c.nli_max_pairs);
  f.get("max_length", &c.max_length);
  f.get("seeds", &c.seeds);
  f.get("jobs", &c.jobs);
  if (doc.is_object() && doc.contains("unseen_task_types")) {
    std::vector<std::string> types;
    f.get("unseen_task_types", &types);
    c.unseen_task_types = types;
  }
  f.get("bootstrap_samples", &c.bootstrap_samples);
  f.get("hybrid_row", &c.hybrid_row);
  f.get("hybrid_free_text", &c.hybrid_free_text);
  f.get("output_dir", &c.output_dir);
  f.finish();
  if (c.generate.config.empty()) {
    throw UserError(path +
                    ": key \"generate\" needs a generator \"config\" (the corpus and the "
                    "coherence pairs)");
  }
  if (c.pretrain.empty() && c.coherence.empty()) {
    throw UserError(path +
                    ": give \"pretrain\", \"coherence\" or both (from scratch is "
                    "`cohex experiment` with an architecture system)");
  }
  if (c.seeds.empty()) throw UserError(path + ": key \"seeds\" must not be empty");
  if (c.jobs < 1 || c.jobs > kMaxParallelJobs) {
    throw UserError(
        fmt::format("{}: key \"jobs\" must be at least 1 and at most {}", path, kMaxParallelJobs));
  }
  if (c.vocab_size < 8) throw UserError(path + ": key \"vocab_size\" must be at least 8");
  for (std::string* p : {&c.architecture, &c.pretrain, &c.coherence, &c.finetune}) {
    if (p->empty()) continue;
    *p = resolve_data_path(*p, dir);
    if (!fs::is_regular_file(*p)) throw UserError(path + ": file not found: " + *p);
  }
  if (c.nli_max_pairs < 0) throw UserError(path + ": key \"nli_max_pairs\" must be at least 0");
  for (std::string& p : c.nli_corpora) {
    p = resolve_data_path(p, dir);
    if (!fs::is_regular_file(p)) {
      throw UserError(path + ": nli_corpora: file not found: " + p +
                      " (an NLI corpus in JSON Lines, e.g. MNLI's multinli_1.0_train.jsonl: "
                      "README, \"Offline pre-training\")");
    }
  }
  if (!c.output_dir.empty()) c.output_dir = resolve_data_path(c.output_dir, "");
  return c;
}

namespace {

// What both the run and --dry-run resolve before anything is written.
struct ResolvedRecipe {
  fs::path out;                     // the recipe's output folder
  std::string split_dir;            // absolute
  std::string train, val, test;     // the split files
  std::vector<std::string> unseen;  // Table IV's task types, kept out of every stage
  OutputDirRule rule;               // how the output folder may be taken
};

ResolvedRecipe resolve_recipe(const RecipeConfig& config, const RecipeRunOptions& options) {
  ResolvedRecipe r;
  r.out = fs::absolute(!options.output_dir.empty()  ? fs::path(options.output_dir)
                       : !config.output_dir.empty() ? fs::path(config.output_dir)
                                                    : fs::path("experiments") / config.name);
  r.split_dir = fs::absolute(resolve_coexp_path(
                                 options.split_dir.empty() ? config.split_dir : options.split_dir,
                                 "split_dir"))
                    .string();
  // Joined as paths, so that a split_dir given with a trailing '/' names no "dir//train.csv".
  const fs::path split_path = fs::path(r.split_dir).lexically_normal();
  r.train = (split_path / "train.csv").string();
  r.val = (split_path / "val.csv").string();
  r.test = (split_path / "test.csv").string();
  for (const std::string& f : {r.train, r.val, r.test}) {
    if (!fs::is_regular_file(f)) throw UserError(f + ": split file not found");
  }
  if (!options.init.empty() && !fs::is_regular_file(fs::path(options.init) / "config.json")) {
    throw UserError("--init " + options.init +
                    ": not a model folder (no config.json; expected e.g. a pretrain run's "
                    "final/ or a train run's best/)");
  }
  if (!options.until.empty()) {
    const std::vector<std::string> stages = {"data", "vocab", "pretrain", "coherence"};
    if (std::find(stages.begin(), stages.end(), options.until) == stages.end()) {
      throw UserError("--until " + options.until +
                      ": not a stage before the fine-tuning (expected data, vocab, pretrain or "
                      "coherence)");
    }
    if (!options.init.empty()) {
      throw UserError("--until " + options.until +
                      " with --init: --init skips the stages before the fine-tuning");
    }
    if ((options.until == "pretrain" && config.pretrain.empty()) ||
        (options.until == "coherence" && config.coherence.empty())) {
      throw UserError("--until " + options.until + ": " + config.source + " has no \"" +
                      options.until + "\" stage");
    }
  }
  r.rule.command = "recipe";
  r.rule.force = options.force;
  r.rule.inputs = {config.source, r.split_dir, options.init};
  // Table IV's task types are the split's (those its test split holds out): every stage keeps them
  // out.
  r.unseen = data::resolve_unseen_task_types(r.test, config.unseen_task_types,
                                                config.source + ": unseen_task_types")
                 .types;
  check_generator_keeps_unseen_out(config.generate.config, r.unseen, config.source);
  return r;
}

// Stage "nli": the corpora's pairs (dir/pairs.jsonl) and their texts as a pre-training corpus
// (dir/text.jsonl, read_corpus's {"text", "text_pair"}). A pair that is one of the split's
// validation or test pairs, or whose task type is held out, is refused: nothing derived from the
// test split trains (a stage that saw one would leak it into every fine-tuned row), validation
// chooses, and Table IV's task types stay unseen.
void convert_nli_corpora(const RecipeConfig& config, const ResolvedRecipe& r, const fs::path& dir) {
  eval::PairKeys held = eval::pair_keys(read_pairs_tsv(r.val));
  held.merge(eval::pair_keys(read_pairs_tsv(r.test)));
  std::vector<PairRecord> kept;
  int64_t skipped = 0;
  for (const std::string& file : config.nli_corpora) {
    NliCorpus corpus = read_nli_corpus(file);
    skipped += corpus.skipped;
    data::check_unseen_stay_unseen(corpus.pairs, r.unseen, file,
                                      "leave them out of the corpus, or change the recipe's "
                                      "\"unseen_task_types\"");
    for (PairRecord& p : corpus.pairs) {
      if (held.count({p.premise, p.hypothesis})) {
        throw UserError(file + ": pair " + p.task_id +
                        " is a pair of the split's validation or test file; the corpora must not "
                        "hold them (" +
                        r.val + ", " + r.test + ")");
      }
      kept.push_back(std::move(p));
    }
  }
  const size_t read = kept.size();
  if (config.nli_max_pairs > 0 && read > static_cast<size_t>(config.nli_max_pairs)) {
    // A seeded sample (the first nli_max_pairs of a fixed-seed shuffle), in file order.
    std::vector<int64_t> order = train::epoch_order(static_cast<int64_t>(read), true, 0, 0);
    order.resize(static_cast<size_t>(config.nli_max_pairs));
    std::sort(order.begin(), order.end());
    std::vector<PairRecord> sample;
    for (int64_t i : order) sample.push_back(std::move(kept[static_cast<size_t>(i)]));
    kept = std::move(sample);
  }
  std::string texts;
  for (const PairRecord& p : kept) {
    texts += OrderedJson{{"text", p.premise}, {"text_pair", p.hypothesis}}.dump() + "\n";
  }
  write_file_atomic(dir / "text.jsonl", texts);
  write_file_atomic(dir / "pairs.jsonl", format_pairs_jsonl(kept));  // last: the "done" file
  status(
      "recipe: nli: {} pairs from {} file(s) ({} kept); {} line(s) without a gold label "
      "skipped\n",
      read, config.nli_corpora.size(), kept.size(), skipped);
}

// The stage configs as the run will read them: the recipe fills their data, init and output
// folder itself, so those keys are given placeholders that parse. UserError naming the recipe
// key whose overrides do not apply or parse.
void check_stage_configs(const RecipeConfig& config) {
  if (!config.pretrain.empty()) {
    Json doc = read_json_file(config.pretrain);
    for (const char* filled : {"model.init=-", "corpus.files=[\"-\"]", "output_dir=-"}) {
      apply_override(&doc, filled);
    }
    train::parse_pretrain_config(doc, config.pretrain);
  }
  struct StageConfig {
    const std::string& path;
    const std::vector<std::string>& set;
    const char* key;
  };
  for (const StageConfig& stage :
       {StageConfig{config.coherence, config.coherence_set, "coherence_set"},
        StageConfig{config.finetune, config.finetune_set, "finetune_set"}}) {
    if (stage.path.empty()) continue;
    Json doc = read_json_file(stage.path);
    for (const char* filled : {"data.train=-", "data.val=-", "model.init=-", "output_dir=-"}) {
      apply_override(&doc, filled);
    }
    for (const std::string& o : stage.set) {
      try {
        apply_override(&doc, o);
      } catch (const UserError& e) {
        throw UserError(config.source + ": " + stage.key + ": " + e.what());
      }
    }
    // A key the overrides add is named with the recipe key that added it.
    train::parse_train_config(
        doc, stage.set.empty() ? stage.path
                               : config.source + ": " + stage.key + " applied to " + stage.path);
  }
}

}  // namespace

std::string plan_recipe(const RecipeConfig& config, const RecipeRunOptions& options) {
  const ResolvedRecipe r = resolve_recipe(config, options);
  const OutputDirState state = check_output_dir(r.out, r.rule);
  check_stage_configs(config);
  const std::vector<long long> seeds = options.seeds.empty() ? config.seeds : options.seeds;
  std::string plan = fmt::format(
      "recipe {} (dry run: every input found and parsed; nothing written)\n"
      "  output folder  {} ({})\n  split          {}\n  Table IV types  {}\n",
      config.name, r.out.string(),
      state == OutputDirState::kAbsent  ? "to be created"
      : state == OutputDirState::kOurs  ? "a previous recipe's output; finished stages are kept"
      : state == OutputDirState::kEmpty ? "empty"
                                        : "not a recipe's output; taken because of --force",
      r.split_dir, r.unseen.empty() ? "(none)" : quoted_list(r.unseen));
  auto with_set = [](const std::vector<std::string>& set) {
    return set.empty() ? std::string() : fmt::format(" (set {})", fmt::join(set, ", "));
  };
  bool stopped = false;  // past --until's stage
  auto line = [&](const std::string& name, const fs::path& done, const std::string& what) {
    if (stopped) return;
    plan += fmt::format("  {:<14} {} -> {}{}\n", name, what, done.parent_path().string(),
                        fs::exists(done) ? " (done; skipped)" : "");
    stopped = name == options.until;
  };
  if (options.init.empty()) {
    if (!config.nli_corpora.empty()) {
      line("nli", r.out / "nli" / "pairs.jsonl",
           fmt::format("{}", fmt::join(config.nli_corpora, ", ")));
    }
    line("data", r.out / "finetune" / "data" / "generated.json",
         fmt::format("{} ({} triplets)", config.generate.config, config.generate.count));
    line("vocab", r.out / "vocab" / "config.json",
         fmt::format("{} pieces, {}", config.vocab_size, config.architecture));
    if (!config.pretrain.empty())
      line("pretrain", r.out / "pretrain" / "metrics.json", config.pretrain);
    if (!config.coherence.empty()) {
      line("coherence", r.out / "coherence" / "metrics.json",
           config.coherence + with_set(config.coherence_set));
    }
  } else {
    plan += fmt::format("  {:<14} {} (the stages before are not run)\n", "init", options.init);
  }
  if (stopped) {
    return plan + fmt::format("  (stops after {}: no fine-tuning; the test split is not scored)\n",
                              options.until);
  }
  plan += fmt::format(
      "  {:<14} {}{} over seeds {}{}{} -> {}\n", "finetune+eval", config.finetune,
      with_set(config.finetune_set), Json(seeds).dump(),
      recipe_jobs(config, options) > 1 ? fmt::format(" ({} at once)", recipe_jobs(config, options))
                                       : "",
      config.hybrid_row || config.hybrid_free_text ? ", and the rows with the rule checker first"
                                                   : "",
      (r.out / "finetune").string());
  return plan;
}

namespace {

// The recipe's stages in its claimed output folder: each runs unless its output is complete and
// its fingerprint matches (a stage made with other settings or inputs is refused, or with
// --retrain removed and made again); its fingerprint is written before it runs (an interrupted
// stage is recognised) and its wall time goes to timings.json. A skipped stage keeps the time
// measured when it ran.
class RecipeStages {
 public:
  RecipeStages(const RecipeConfig& config, const RecipeRunOptions& options, const ResolvedRecipe& r)
      : config_(config), options_(options), r_(r), out_(r.out) {
    if (fs::exists(out_ / "timings.json"))
      previous_ = read_json_file((out_ / "timings.json").string());
  }

  const RecipeConfig& config() const { return config_; }
  const RecipeRunOptions& options() const { return options_; }
  const ResolvedRecipe& resolved() const { return r_; }
  const fs::path& out() const { return out_; }

  void run(const std::string& name,
           const fs::path& done,
           const fs::path& output,
           const fs::path& fingerprint_file,
           bool interrupted,
           const std::function<Json()>& fingerprint,
           const std::function<void()>& body) {
    const Json fp = fingerprint();
    const Reuse reuse = check_reuse(
        {fingerprint_file, fs::exists(done) || interrupted,
         "recipe stage " + name + " (" + output.string() + ")", options_.command, "--retrain"},
        fp, options_.retrain);
    if (reuse == Reuse::kReuse && fs::exists(done)) {
      status("recipe: {} done ({}); skipped\n", name, done.string());
      timings_[name] = previous_.is_object() ? previous_.value(name, 0.0) : 0.0;
      return;
    }
    if (reuse == Reuse::kRebuild) fs::remove_all(output);
    status("recipe: {}\n", name);
    fs::create_directories(fingerprint_file.parent_path());
    write_fingerprint(fingerprint_file, fp);
    const auto start = std::chrono::steady_clock::now();
    body();
    write_fingerprint(fingerprint_file, fp);  // a stage that writes its folder whole replaced it
    record(name, start);
  }

  // A stage whose output is a folder keeps its fingerprint inside it.
  void run_folder(const std::string& name,
                  const fs::path& dir,
                  const fs::path& done,
                  const std::function<Json()>& fingerprint,
                  const std::function<void()>& body) {
    run(name, done, dir, dir / "fingerprint.json", fs::exists(dir / "train_log.jsonl"), fingerprint,
        body);
  }

  // After --until's stage: the run ends there, before anything reads the test split.
  bool stop_after(const std::string& name, const std::string& output) const {
    if (name != options_.until) return false;
    status("recipe: stopped after {} ({}); the same command without --until goes on from there\n",
           name, output);
    return true;
  }

  // The wall time since `start` as stage `name`'s, written to timings.json.
  void record(const std::string& name, std::chrono::steady_clock::time_point start) {
    timings_[name] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    write_file_atomic(out_ / "timings.json", timings_.dump(2) + "\n");
  }

  // A resumable training's options: the stage folders belong to the recipe, whose folder was
  // claimed.
  train::RunOptions training_options(const fs::path& dir) const {
    train::RunOptions ro;
    ro.force = true;
    ro.command = options_.command;
    ro.resume = fs::exists(dir / "train_log.jsonl");
    return ro;
  }

 private:
  const RecipeConfig& config_;
  const RecipeRunOptions& options_;
  const ResolvedRecipe& r_;
  fs::path out_;
  OrderedJson timings_ = OrderedJson::object();
  Json previous_;  // timings.json of the previous run
};

// Where the generated pairs live: where the fine-tuning experiment finds them, so that its
// `novel` subset excludes them too.
std::string generated_path(const fs::path& out) {
  return (out / "finetune" / "data" / "generated.json").string();
}

// Stages nli (when corpora are named), data and vocab; returns the corpus files of the stages
// after (the training split, the generated pairs, then the corpora's texts), or nullopt when
// --until stopped the run.
std::optional<std::vector<std::string>> run_data_stages(RecipeStages* stages) {
  const RecipeConfig& config = stages->config();
  const ResolvedRecipe& r = stages->resolved();
  const fs::path& out = stages->out();
  const std::string generated = generated_path(out);
  // The corpora's texts join every stage's corpus; the generated pairs stay the first.
  std::vector<std::string> corpus_files = {r.train, generated};
  const fs::path nli = out / "nli";
  if (!config.nli_corpora.empty()) {
    stages->run_folder(
        "nli", nli, nli / "pairs.jsonl",
        [&] {
          return fingerprint_of(Json{{"nli_corpora", config.nli_corpora},
                                     {"nli_max_pairs", config.nli_max_pairs},
                                     {"split", {{"val", r.val}, {"test", r.test}}},
                                     {"unseen_task_types", r.unseen}},
                                {"nli_corpora", "split.val", "split.test"}, {});
        },
        [&] { convert_nli_corpora(config, r, nli); });
    corpus_files.push_back((nli / "text.jsonl").string());
  }
  stages->run(
      "data", generated, generated, generated_fingerprint_file(generated), false,
      [&] { return generated_data_fingerprint(config.generate); },
      [&] { generate_data(config.generate, generated); });
  if (stages->stop_after("data", generated)) return std::nullopt;
  const auto vocab_fingerprint = [&] {
    return fingerprint_of(
        Json{{"corpus", {{"files", corpus_files}, {"exclude_task_types", r.unseen}}},
             {"vocab_size", config.vocab_size},
             {"architecture", config.architecture}},
        {"corpus.files", "architecture"}, {});
  };
  stages->run_folder("vocab", out / "vocab", out / "vocab" / "config.json", vocab_fingerprint, [&] {
    train::VocabOptions v;
    v.inputs = corpus_files;
    v.excluded_task_types = r.unseen;
    v.out = out / "vocab";
    v.vocab_size = config.vocab_size;
    v.architecture = config.architecture;
    v.force = true;
    train::build_vocabulary(v);
  });
  if (stages->stop_after("vocab", (out / "vocab" / "config.json").string())) return std::nullopt;
  return corpus_files;
}

// Stage pretrain: masked-language-model pre-training from `init` on the corpus; returns the
// encoder's folder.
std::string run_pretrain_stage(RecipeStages* stages,
                               const std::string& init,
                               const std::vector<std::string>& corpus_files) {
  const fs::path dir = stages->out() / "pretrain";
  const auto pretrain_config = [&] {
    return train::load_pretrain_config(
        stages->config().pretrain,
        {"model.init=" + init, "model.tokenizer=", "corpus.files=" + quoted_list(corpus_files),
         "corpus.val_files=[]",
         "corpus.exclude_task_types=" + quoted_list(stages->resolved().unseen),
         "output_dir=" + dir.string()});
  };
  stages->run_folder(
      "pretrain", dir, dir / "metrics.json",
      [&] { return pretraining_fingerprint(train::to_json(pretrain_config())); },
      [&] { train::run_pretraining(pretrain_config(), stages->training_options(dir)); });
  return (dir / "final").string();
}

// Stage coherence: a first coherence training from `init` on the generated pairs (and the
// corpora's, in one training file); returns its best checkpoint.
std::string run_coherence_stage(RecipeStages* stages, const std::string& init) {
  const RecipeConfig& config = stages->config();
  const fs::path& out = stages->out();
  const fs::path dir = out / "coherence";
  const std::string generated = generated_path(out);
  // The recipe's own settings first, then the stage's placements, which they may not move.
  std::vector<std::string> overrides = config.coherence_set;
  std::string data = generated;
  if (!config.nli_corpora.empty()) {
    // One training file: the generated pairs, then the corpora's (the trainer shuffles).
    data = (out / "coherence-data" / "train.jsonl").string();
  }
  for (std::string o :
       {"model.init=" + init, std::string("model.tokenizer="), "data.train=" + data,
        "data.val=" + stages->resolved().val, std::string("data.test="),
        fmt::format("model.max_length={}", config.max_length), "output_dir=" + dir.string()}) {
    overrides.push_back(std::move(o));
  }
  const auto coherence_data = [&] {
    return format_pairs_jsonl(data::read_pairs_file(generated)) +
           read_file(out / "nli" / "pairs.jsonl");
  };
  stages->run_folder(
      "coherence", dir, dir / "metrics.json",
      [&] {
        std::map<std::string, std::string> known;
        if (!config.nli_corpora.empty()) known[data] = "sha256:" + sha256_hex(coherence_data());
        return planned_training_fingerprint(config.coherence, overrides, known);
      },
      [&] {
        if (!config.nli_corpora.empty()) write_file_atomic(data, coherence_data());
        train::TrainConfig tc = train::load_train_config(config.coherence, overrides);
        train::run_training(tc, stages->training_options(dir));
      });
  return (dir / "best").string();
}

// The stages before the fine-tuning; returns the model folder it starts from (--init's when
// given: the stages are not run), or nullopt when --until stopped the run.
std::optional<std::string> run_stages_before_finetuning(RecipeStages* stages) {
  const RecipeConfig& config = stages->config();
  if (!stages->options().init.empty()) return stages->options().init;
  const std::optional<std::vector<std::string>> corpus_files = run_data_stages(stages);
  if (!corpus_files) return std::nullopt;
  std::string init = (stages->out() / "vocab" / "config.json").string();
  if (!config.pretrain.empty()) {
    init = run_pretrain_stage(stages, init, *corpus_files);
    if (stages->stop_after("pretrain", init)) return std::nullopt;
  }
  if (!config.coherence.empty()) {
    init = run_coherence_stage(stages, init);
    if (stages->stop_after("coherence", init)) return std::nullopt;
  }
  return init;
}

// The paper's fine-tuning and Tables I–IV: an experiment of one system over the seeds, started
// from `init`, and the rows with the rule checker first that the recipe asks for.
ExperimentConfig finetune_experiment(const RecipeConfig& config,
                                     const RecipeRunOptions& options,
                                     const ResolvedRecipe& r,
                                     const std::string& init) {
  ExperimentConfig ec;
  ec.name = config.name;
  ec.description = config.description;
  ec.data.split_dir = r.split_dir;
  ec.generate = config.generate;  // made above: the experiment reuses it (novel subset)
  ec.seeds = options.seeds.empty() ? config.seeds : options.seeds;
  ec.data.unseen_task_types = r.unseen;
  ec.bootstrap_samples = config.bootstrap_samples;
  ec.output_dir = (r.out / "finetune").string();
  SystemConfig s;
  s.name = "Offline recipe";
  s.hub_id = "(no download: " + fs::path(init).filename().string() + ")";
  s.model = fs::absolute(init).string();
  s.mode = SystemMode::kFineTune;
  s.recipe = config.finetune;
  s.set = config.finetune_set;
  s.max_length = config.max_length;
  s.source = config.source;
  ec.systems = {s};
  for (const bool free_text : {false, true}) {
    if (!(free_text ? config.hybrid_free_text : config.hybrid_row)) continue;
    SystemConfig hybrid;
    hybrid.name = s.name + (free_text ? " + rules (free text)" : " + rules");
    hybrid.mode = SystemMode::kHybrid;
    hybrid.fallback = s.name;
    hybrid.free_text = free_text;
    hybrid.source = config.source;
    ec.systems.push_back(hybrid);
  }
  return ec;
}

}  // namespace

ExperimentSummary run_recipe(const RecipeConfig& config, const RecipeRunOptions& options) {
  const ResolvedRecipe r = resolve_recipe(config, options);
  claim_output_dir(r.out, r.rule);
  RecipeStages stages(config, options, r);
  const std::optional<std::string> init = run_stages_before_finetuning(&stages);
  if (!init) return {};

  const ExperimentConfig ec = finetune_experiment(config, options, r, *init);
  ExperimentRunOptions eo;
  eo.command = options.command;
  eo.force = true;
  eo.config_path = config.source;
  eo.jobs = recipe_jobs(config, options);
  eo.retrain = options.retrain;
  // Like the stages above, a line before the longest part (it reuses finished seeds itself).
  status("recipe: finetune+eval ({} seed(s){})\n", ec.seeds.size(),
         eo.jobs > 1 ? fmt::format(", {} at once", eo.jobs) : "");
  const auto start = std::chrono::steady_clock::now();
  ExperimentSummary summary = run_experiment(ec, eo);
  stages.record("finetune+eval", start);
  Json resolved = recipe_json(config);
  resolved["init"] = *init;
  write_run_info(r.out.string(), options.command, resolved, ec.seeds.front());
  return summary;
}

}  // namespace cohex::pipeline
