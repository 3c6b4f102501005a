#include "pipeline/quickstart.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/file_util.h"
#include "core/interrupt.h"
#include "core/output_dir.h"
#include "core/paths.h"
#include "core/progress.h"
#include "core/run_info.h"
#include "data/dataset.h"
#include "data/pairs.h"
#include "data/split.h"
#include "eval/run_eval.h"
#include "generator/generator.h"
#include "model/deberta_v3_vocab.h"
#include "pipeline/experiment.h"
#include "pipeline/html_report.h"
#include "train/model_init.h"
#include "train/trainer.h"

namespace cohex::pipeline {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string resolve_against(const std::string& path, const std::string& dir) {
  if (path.empty() || fs::path(path).is_absolute() || dir.empty()) return path;
  return (fs::path(dir) / path).lexically_normal().string();
}

// The most frequent label of `pairs` (ties: the first in C, E, N order).
Coherence majority_label(const std::vector<PairRecord>& pairs) {
  std::array<long long, kNumCoherence> counts{};
  for (const PairRecord& p : pairs) {
    if (auto c = parse_coherence(p.label)) ++counts[static_cast<int>(*c)];
  }
  int best = 0;
  for (int c = 1; c < kNumCoherence; ++c) {
    if (counts[c] > counts[best]) best = c;
  }
  return static_cast<Coherence>(best);
}

// Where a track's files go, and what it was given.
struct TrackInputs {
  std::string name;
  std::string title;
  fs::path dir;        // the folder being written (under the temporary name)
  fs::path final_dir;  // where it will be once the run completes
  std::string train, val, test;
  std::vector<std::string> set;        // recipe overrides
  int epochs = 1;                      // epochs of the training (QuickstartSizes)
  std::optional<int> max_train_pairs;  // sample the training pairs down to this many
};

// The training pairs of a track: its train.csv, or a stratified sample of at most
// max_train_pairs (the experiment runner's data-size ablation), kept beside the run at
// *train_path.
std::vector<PairRecord> track_training_pairs(const QuickstartConfig& config,
                                             const TrackInputs& in,
                                             std::string* train_path) {
  std::vector<PairRecord> train_pairs = read_pairs_tsv(in.train);
  *train_path = in.train;
  if (in.max_train_pairs && static_cast<int>(train_pairs.size()) > *in.max_train_pairs) {
    TrainDataFilter filter;
    filter.fraction = static_cast<double>(*in.max_train_pairs) / train_pairs.size();
    train_pairs = filter_train_pairs(train_pairs, filter, config.split_seed);
    *train_path = (in.dir / "data" / "train-sample.csv").string();
    write_pairs_tsv(*train_path, train_pairs);
  }
  return train_pairs;
}

// (b) A DeBERTa-v3-style vocabulary, from the training pairs only (no test text), and (c) the
// architecture with the vocabulary's size: in.dir/vocab then holds a config.json and the
// tokenizer files, which is what an architecture `init` needs. Returns its piece count.
int build_track_vocabulary(const QuickstartConfig& config,
                           const TrackInputs& in,
                           const std::vector<PairRecord>& train_pairs) {
  status("quickstart [{}]: SentencePiece vocabulary ({} pieces wanted)\n", in.name,
         config.vocab_size);
  const fs::path vocab_dir = in.dir / "vocab";
  std::vector<std::string> texts;
  for (const PairRecord& p : train_pairs) {
    texts.push_back(p.premise);
    texts.push_back(p.hypothesis);
  }
  model::DebertaV3VocabOptions vo;
  vo.vocab_size = config.vocab_size;
  model::DebertaV3Vocab vocab;
  {
    Progress progress("vocabulary", 1);
    vocab = model::train_deberta_v3_vocab(texts, vocab_dir, vo);
    progress.update(1);
    progress.finish(fmt::format("{} pieces from {} sentences", vocab.pieces, vocab.sentences));
  }
  Json arch = read_json_file(config.architecture);
  if (!arch.is_object()) throw UserError(config.architecture + ": expected a JSON object");
  arch["vocab_size"] = vocab.size;
  write_file_atomic(vocab_dir / "config.json", arch.dump(2) + "\n");
  return vocab.pieces;
}

// The track's training config: the recipe with the track's overrides, then its placements (the
// from-scratch model of in.dir/vocab, its data, its output folder) and its epochs.
train::TrainConfig track_train_config(const QuickstartConfig& config,
                                      const TrackInputs& in,
                                      const std::string& train_path) {
  std::vector<std::string> overrides = in.set;
  overrides.push_back("model.init=" + (in.dir / "vocab" / "config.json").string());
  overrides.push_back("model.tokenizer=");
  overrides.push_back("data.train=" + train_path);
  overrides.push_back("data.val=" + in.val);
  overrides.push_back("data.test=");
  overrides.push_back(fmt::format("train.seed={}", config.train_seed));
  overrides.push_back("output_dir=" + (in.dir / "train").string());
  train::TrainConfig tc = train::load_train_config(config.recipe, overrides);
  tc.train.epochs = in.epochs;
  return tc;
}

// (d) Tables I–IV on the test split with the best checkpoint of `tr`, and the majority-class
// baseline beside them (in.dir/baseline.json).
void evaluate_track(const QuickstartConfig& config,
                    const TrackInputs& in,
                    const train::TrainConfig& tc,
                    const train::TrainResult& tr,
                    const std::vector<PairRecord>& train_pairs,
                    const std::vector<PairRecord>& test_pairs,
                    const std::string& command,
                    QuickstartTrack* track) {
  status("quickstart [{}]: evaluating on {} test pairs\n", in.name, track->test_pairs);
  eval::EvalCommandOptions eo;
  eo.data_path = in.test;
  eo.model_dir = tr.best_dir.string();
  eo.out_dir = (in.dir / "eval").string();
  eo.max_length = tc.model.max_length > 0 ? tc.model.max_length : 512;
  eo.system_name = "quickstart (from scratch)";
  eo.unseen_task_types = config.unseen_task_types;       // the quickstart's own split's
  eo.eval.unseen_task_types = config.unseen_task_types;  // and its baseline's, below
  track->eval = eval::run_eval(eo, command);
  track->unseen_task_types = config.unseen_task_types;

  track->majority = majority_label(train_pairs);
  track->baseline = eval::evaluate(
      test_pairs, std::vector<Coherence>(test_pairs.size(), track->majority), eo.eval);
  OrderedJson baseline;
  baseline["system"] = "majority class";
  baseline["label"] = to_string(track->majority);
  baseline["label_from"] = "the most frequent label of train.csv";
  baseline["report"] = eval::report_json(track->baseline);
  write_file_atomic(in.dir / "baseline.json", baseline.dump(2) + "\n");
}

// Vocabulary → architecture → training → evaluation → baseline, for one split.
QuickstartTrack run_track(const QuickstartConfig& config,
                          const TrackInputs& in,
                          const std::string& command) {
  const auto started = Clock::now();
  QuickstartTrack track;
  track.name = in.name;
  track.title = in.title;
  track.dir = in.final_dir;
  std::string train_path;
  const std::vector<PairRecord> train_pairs = track_training_pairs(config, in, &train_path);
  track.train_pairs = static_cast<long long>(train_pairs.size());
  track.val_pairs = static_cast<long long>(read_pairs_tsv(in.val).size());
  const std::vector<PairRecord> test_pairs = read_pairs_tsv(in.test);
  track.test_pairs = static_cast<long long>(test_pairs.size());
  track.vocab_pieces = build_track_vocabulary(config, in, train_pairs);

  const train::TrainConfig tc = track_train_config(config, in, train_path);
  track.epochs = tc.train.epochs;
  track.learning_rate = tc.train.learning_rate;
  status(
      "quickstart [{}]: training from scratch on {} pairs ({} epoch{}, learning rate {:g}, "
      "batch size {})\n",
      in.name, track.train_pairs, tc.train.epochs, tc.train.epochs == 1 ? "" : "s",
      tc.train.learning_rate, tc.train.batch_size);
  train::RunOptions ro;
  ro.command = command;
  const train::TrainResult tr = train::run_training(tc, ro);
  track.steps = tr.steps;
  track.best_val_macro_f1 = tr.best_val_macro_f1;
  {
    train::InitializedModel best = train::load_model_folder(tr.best_dir);
    for (const auto& p : best.model->parameters()) track.parameters += p.numel();
  }
  evaluate_track(config, in, tc, tr, train_pairs, test_pairs, command, &track);
  track.seconds = seconds_since(started);
  return track;
}

// (a) Generates the counterfactual data and splits it as the paper does.
void generate_data(const QuickstartConfig& config, int count, const fs::path& dir) {
  status("quickstart [generated]: generating {} counterfactual triplets ({})\n", count,
         config.datagen);
  generator::DatagenOptions d;
  d.config = config.datagen;
  d.out = (dir / "dataset.json").string();
  d.seed = static_cast<uint64_t>(config.seed);
  d.count = count;
  generator::GenerationReport report = generator::run_datagen(d);
  for (const std::string& w : report.warnings) fmt::print(stderr, "datagen: warning: {}\n", w);

  // The generated records are all counterfactual; those of the unseen task types go to test
  // only, as the authors' split does with RoboFail's unseen tasks.
  data::PairOptions po;
  po.unseen_task_types = config.unseen_task_types;
  po.hold_out_unseen_counterfactuals = true;
  data::PairSets pairs = data::build_pairs({}, data::read_triplets_json(d.out), po);
  data::SplitOptions so;
  so.seed = static_cast<uint32_t>(config.split_seed);
  data::PairSplit split = data::paper_split(pairs, so);
  write_pairs_tsv((dir / "data" / "train.csv").string(), split.train);
  write_pairs_tsv((dir / "data" / "val.csv").string(), split.val);
  write_pairs_tsv((dir / "data" / "test.csv").string(), split.test);
  status(
      "quickstart [generated]: split {} train / {} val / {} test pairs ({} of them from "
      "the unseen task types)\n",
      split.train.size(), split.val.size(), split.test.size(), pairs.test_only.size());
}

OrderedJson config_json(const QuickstartConfig& c) {
  OrderedJson j;
  j["description"] = c.description;
  j["datagen"] = c.datagen;
  j["count"] = c.count;
  j["seed"] = c.seed;
  j["unseen_task_types"] = c.unseen_task_types;
  j["split_seed"] = c.split_seed;
  j["vocab_size"] = c.vocab_size;
  j["architecture"] = c.architecture;
  j["recipe"] = c.recipe;
  j["set"] = c.set;
  j["paper_set"] = c.paper_set;
  j["train_seed"] = c.train_seed;
  j["reference_minutes"] = c.reference_minutes;
  return j;
}

OrderedJson track_json(const QuickstartTrack& t) {
  OrderedJson j;
  j["name"] = t.name;
  j["dir"] = t.dir.string();
  j["pairs"] = {{"train", t.train_pairs}, {"val", t.val_pairs}, {"test", t.test_pairs}};
  j["vocab_pieces"] = t.vocab_pieces;
  j["parameters"] = t.parameters;
  j["epochs"] = t.epochs;
  j["learning_rate"] = t.learning_rate;
  j["steps"] = t.steps;
  j["best_val_macro_f1"] = t.best_val_macro_f1;
  OrderedJson test;
  for (const auto& s : t.eval.subsets) test[s.name] = s.metrics.macro_f1;
  OrderedJson base;
  for (const auto& s : t.baseline.subsets) base[s.name] = s.metrics.macro_f1;
  j["test_macro_f1"] = test;
  j["baseline"] = {{"label", to_string(t.majority)}, {"test_macro_f1", base}};
  j["seconds"] = std::round(t.seconds * 10.0) / 10.0;
  return j;
}

}  // namespace

QuickstartConfig parse_quickstart_config(const Json& doc,
                                         const std::string& source,
                                         const std::string& dir) {
  if (!doc.is_object()) throw UserError(source + ": expected a JSON object");
  QuickstartConfig c;
  c.unseen_task_types = data::kPaperUnseenTaskTypes;
  JsonFields f(doc, source);
  f.get("description", &c.description);
  f.require("datagen", &c.datagen);
  f.get("count", &c.count);
  f.get("seed", &c.seed);
  f.get("unseen_task_types", &c.unseen_task_types);
  f.get("split_seed", &c.split_seed);
  f.get("vocab_size", &c.vocab_size);
  f.require("architecture", &c.architecture);
  f.require("recipe", &c.recipe);
  f.get("set", &c.set);
  f.get("paper_set", &c.paper_set);
  f.get("train_seed", &c.train_seed);
  f.get("reference_minutes", &c.reference_minutes);
  f.finish();
  if (c.count < 10) throw UserError(source + ": key \"count\" must be at least 10");
  if (c.vocab_size < 8) throw UserError(source + ": key \"vocab_size\" must be at least 8");
  if (!(c.reference_minutes > 0)) {
    throw UserError(source + ": key \"reference_minutes\" must be positive");
  }
  if (c.split_seed < 0 || c.split_seed > 0xffffffffLL) {
    throw UserError(source + ": key \"split_seed\" must be in [0, 2^32)");
  }
  c.datagen = resolve_against(c.datagen, dir);
  c.architecture = resolve_against(c.architecture, dir);
  c.recipe = resolve_against(c.recipe, dir);
  for (const auto* p : {&c.datagen, &c.architecture, &c.recipe}) {
    if (!fs::is_regular_file(*p)) throw UserError(source + ": " + *p + ": file not found");
  }
  c.source = source;
  return c;
}

QuickstartConfig load_quickstart_config(const std::string& path) {
  Json doc = read_json_file(path);
  return parse_quickstart_config(doc, path, fs::path(path).parent_path().string());
}

std::string default_quickstart_config() { return (configs_dir() / "quickstart.json").string(); }

QuickstartSizes quickstart_sizes(const QuickstartConfig& config, const QuickstartOptions& options) {
  if (options.minutes < 0 || options.minutes > 24 * 60) {
    throw UserError(fmt::format("--minutes {:g}: expected a budget in (0, 1440]", options.minutes));
  }
  if (options.count && *options.count < 10) throw UserError("--count must be at least 10");
  if (options.epochs && *options.epochs < 1) throw UserError("--epochs must be at least 1");
  QuickstartSizes s;
  s.scale = options.minutes > 0 ? options.minutes / config.reference_minutes : 1.0;
  s.count = options.count ? *options.count
                          : std::max(100, static_cast<int>(std::lround(config.count * s.scale)));
  s.minutes = options.minutes > 0 ? options.minutes : config.reference_minutes;
  // The recipe's epochs with the config's overrides (no file it names is opened).
  auto recipe_epochs = [&](const std::vector<std::string>& set) {
    Json doc = read_json_file(config.recipe);
    for (const std::string& o : set) apply_override(&doc, o);
    return train::parse_train_config(doc, config.recipe).train.epochs;
  };
  s.epochs = options.epochs ? *options.epochs : recipe_epochs(config.set);
  s.paper_epochs =
      options.epochs
          ? *options.epochs
          : std::max(1, static_cast<int>(std::lround(recipe_epochs(config.paper_set) * s.scale)));
  return s;
}

std::string quickstart_plan_line(const QuickstartOptions& options,
                                 const QuickstartSizes& sizes,
                                 bool paper_split,
                                 const std::string& out) {
  auto epochs = [](int n) { return fmt::format("{} epoch{}", n, n == 1 ? "" : "s"); };
  std::string line =
      fmt::format("quickstart: {} generated triplets ({})", sizes.count, epochs(sizes.epochs));
  if (paper_split) line += fmt::format(", the paper's split ({})", epochs(sizes.paper_epochs));
  std::vector<std::string> chosen;
  if (!options.count) chosen.push_back("the triplet count");
  if (paper_split && !options.epochs) chosen.push_back("the paper split's epochs");
  if (!chosen.empty()) {
    line += fmt::format("; {} from the budget of {:g} min (scale {:.2f})",
                        fmt::join(chosen, " and "), sizes.minutes, sizes.scale);
  }
  return line + "; output " + out + "\n";
}

namespace {

// The authors' split for the second track (e), when it is to run and is found; otherwise
// nullopt, with *note saying why it did not run.
std::optional<fs::path> find_paper_split(const QuickstartOptions& options, std::string* note) {
  if (!options.paper_split) {
    *note = "skipped (--no-paper-split)";
    return std::nullopt;
  }
  std::optional<fs::path> coexp = find_coexp_dir();
  if (coexp && !fs::exists(*coexp / "preprocessed" / "test.csv")) {
    *note = (*coexp / "preprocessed").string() + " has no test.csv";
    return std::nullopt;
  }
  if (!coexp) {
    *note =
        "the authors' data was not found ($COHEX_COEXP_DIR, data/coexp/ or ../shared/coexp/; "
        "data/fetch.sh downloads it)";
  }
  return coexp;
}

// What the run resolved (quickstart.json's "resolved", run_info.json's config).
OrderedJson resolved_json(const QuickstartConfig& config,
                          const std::string& config_path,
                          const QuickstartOptions& options,
                          const QuickstartSizes& sizes,
                          const std::optional<fs::path>& coexp,
                          const fs::path& out) {
  OrderedJson resolved;
  resolved["config"] = config_json(config);
  resolved["config_file"] = config_path;
  resolved["minutes"] = sizes.minutes;
  resolved["count"] = sizes.count;
  resolved["epochs"] = options.epochs ? Json(*options.epochs) : Json(nullptr);
  resolved["max_train_pairs"] =
      options.max_train_pairs ? Json(*options.max_train_pairs) : Json(nullptr);
  resolved["paper_split"] = coexp ? Json(coexp->string()) : Json(nullptr);
  resolved["out"] = out.string();
  return resolved;
}

// The track (a)-(d) on generated data in tmp/generated (its split made by generate_data).
TrackInputs generated_track(const QuickstartConfig& config,
                            const QuickstartOptions& options,
                            const QuickstartSizes& sizes,
                            const fs::path& tmp,
                            const fs::path& out) {
  const fs::path gen = tmp / "generated";
  TrackInputs g;
  g.name = "generated";
  g.title = fmt::format(
      "Generated counterfactual data ({} triplets, all ten task types; "
      "unseen: {})",
      sizes.count, fmt::join(config.unseen_task_types, ", "));
  g.dir = gen;
  g.final_dir = out / "generated";
  g.train = (gen / "data" / "train.csv").string();
  g.val = (gen / "data" / "val.csv").string();
  g.test = (gen / "data" / "test.csv").string();
  g.set = config.set;
  g.epochs = sizes.epochs;
  g.max_train_pairs = options.max_train_pairs;
  return g;
}

// The track (e): the same model and recipe on the paper's own split in `coexp`.
TrackInputs paper_split_track(const QuickstartConfig& config,
                              const QuickstartOptions& options,
                              const QuickstartSizes& sizes,
                              const fs::path& coexp,
                              const fs::path& tmp,
                              const fs::path& out) {
  const fs::path pre = coexp / "preprocessed";
  TrackInputs p;
  p.name = "paper-split";
  p.title = "The paper's split (the authors' preprocessed/{train,val,test}.csv)";
  p.dir = tmp / "paper-split";
  p.final_dir = out / "paper-split";
  p.train = (pre / "train.csv").string();
  p.val = (pre / "val.csv").string();
  p.test = (pre / "test.csv").string();
  p.set = config.paper_set;
  p.epochs = sizes.paper_epochs;
  p.max_train_pairs = options.max_train_pairs;
  return p;
}

// quickstart.json, quickstart.md, run_info.json and report.html in the temporary folder `tmp`.
void write_quickstart_files(const fs::path& tmp,
                            const QuickstartResult& result,
                            const OrderedJson& resolved,
                            const QuickstartOptions& options,
                            const QuickstartConfig& config) {
  OrderedJson summary;
  summary["tracks"] = OrderedJson::array();
  for (const auto& t : result.tracks) summary["tracks"].push_back(track_json(t));
  summary["paper_split_note"] = result.paper_split_note;
  summary["seconds"] = std::round(result.seconds * 10.0) / 10.0;
  summary["resolved"] = resolved;
  write_file_atomic(tmp / "quickstart.json", summary.dump(2) + "\n");
  write_file_atomic(tmp / "quickstart.md", result.text);
  write_run_info(tmp.string(), options.command, Json::parse(resolved.dump()), config.seed);
  write_report_beside(tmp, "quickstart");  // report.html (pipeline/html_report.h)
}

}  // namespace

QuickstartResult run_quickstart(const QuickstartOptions& options) {
  const auto started = Clock::now();
  const std::string config_path =
      options.config.empty() ? default_quickstart_config() : options.config;
  const QuickstartConfig config = load_quickstart_config(config_path);
  const QuickstartSizes sizes = quickstart_sizes(config, options);
  const fs::path out = fs::absolute(options.out).lexically_normal();
  OutputDirRule rule;
  rule.command = "quickstart";
  rule.force = options.force;
  rule.inputs = {config_path};
  check_output_dir(out, rule);

  QuickstartResult result;
  const std::optional<fs::path> coexp = find_paper_split(options, &result.paper_split_note);
  status("{}", quickstart_plan_line(options, sizes, coexp.has_value(), out.string()));
  const OrderedJson resolved = resolved_json(config, config_path, options, sizes, coexp, out);

  // The whole quickstart is built in a temporary folder, which an interrupt removes: nothing is
  // left half-written, and a rerun starts again.
  InterruptScope interrupts;
  try {
    write_output_dir(out, rule, [&](const fs::path& tmp) {
      generate_data(config, sizes.count, tmp / "generated");
      result.tracks.push_back(
          run_track(config, generated_track(config, options, sizes, tmp, out), options.command));
      if (coexp) {
        result.tracks.push_back(run_track(
            config, paper_split_track(config, options, sizes, *coexp, tmp, out), options.command));
      }
      result.seconds = seconds_since(started);
      result.text = format_quickstart(result, options.out);
      write_quickstart_files(tmp, result, resolved, options, config);
      // The trainer and the evaluator recorded where they wrote, which is the temporary folder:
      // every path is made the one it will have once renamed into place.
      relocate_recorded_paths(tmp, tmp.string(), out.string());
    });
  } catch (const Interrupted& e) {
    throw Interrupted(e.signal(), signal_name(e.signal()) +
                                      ": quickstart interrupted; its temporary folder "
                                      "was removed and " +
                                      out.string() +
                                      " was left as it was; run it again "
                                      "to start over");
  }
  return result;
}

}  // namespace cohex::pipeline
