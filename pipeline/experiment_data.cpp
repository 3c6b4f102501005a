#include "pipeline/experiment_data.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "data/dataset.h"
#include "data/numpy_random.h"
#include "data/pairs.h"
#include "data/split.h"
#include "data/stats.h"
#include "data/unseen_tasks.h"
#include "eval/paper_numbers.h"
#include "generator/generator.h"
#include "model/deberta_v3_vocab.h"
#include "pipeline/experiment.h"

// The data an experiment trains and evaluates on: its split, its generated datasets, the
// from-scratch vocabulary of an architecture, the per-system training filter and the held-out
// task types, each made once and reused while its fingerprint matches.

namespace cohex::pipeline {
namespace fs = std::filesystem;

ReusableRun reusable(const fs::path& fingerprint_file,
                     bool has_state,
                     const std::string& what,
                     const ReuseContext& ctx) {
  return {fingerprint_file, has_state, what, ctx.rerun, "--retrain"};
}

SplitPaths prepare_split(const ExperimentConfig& config,
                         const std::vector<std::string>& unseen_task_types,
                         const fs::path& out_dir,
                         const ReuseContext& ctx) {
  SplitPaths paths;
  if (!config.data.split_dir.empty()) {
    fs::path dir = resolve_data_path(config.data.split_dir, "");
    paths = {(dir / "train.csv").string(), (dir / "val.csv").string(), (dir / "test.csv").string()};
  } else {
    fs::path dir = out_dir / "data";
    paths = {(dir / "train.csv").string(), (dir / "val.csv").string(), (dir / "test.csv").string()};
    data::SplitFilesOptions s;
    s.robofail_path = resolve_data_path(config.data.rf, "");
    s.counterfactual_path = resolve_data_path(config.data.cf, "");
    s.out_dir = dir.string();
    s.split.seed = static_cast<uint32_t>(config.data.split_seed);
    s.pairs.unseen_task_types = unseen_task_types;
    // The split is made once and reused while its inputs and settings stay the same.
    const Json fingerprint = fingerprint_of(Json{{"data",
                                                  {{"rf", s.robofail_path},
                                                   {"cf", s.counterfactual_path},
                                                   {"split_seed", config.data.split_seed},
                                                   {"unseen_task_types", unseen_task_types}}}},
                                            {"data.rf", "data.cf"}, {});
    const fs::path fingerprint_file = out_dir / "split.fingerprint.json";
    const Reuse reuse = check_reuse(
        reusable(fingerprint_file, fs::exists(paths.test), "the split in " + dir.string(), ctx),
        fingerprint, ctx.retrain);
    if (reuse != Reuse::kReuse) {
      // The experiment owns its folder (claimed in run_experiment); data/ is its own part. Its
      // run_info.json records the held-out task types, so the split is scored alike anywhere.
      s.force = true;
      data::write_split_files(
          s, fmt::format("cohex split (for experiment {}) --rf {} --cf {} --seed {} "
                         "--unseen-task-types \"{}\"",
                         config.name, s.robofail_path, s.counterfactual_path,
                         config.data.split_seed, fmt::join(unseen_task_types, ",")));
      write_fingerprint(fingerprint_file, fingerprint);
      status("experiment: split written to {}\n", dir.string());
    }
  }
  for (const auto* p : {&paths.train, &paths.val, &paths.test}) {
    if (!fs::exists(*p)) throw UserError(*p + ": split file not found");
  }
  return paths;
}

void generate_data(const GeneratedDataConfig& g, const std::string& out) {
  generator::DatagenOptions d;
  d.config = g.config;
  d.out = out;
  if (g.seed >= 0) d.seed = static_cast<uint64_t>(g.seed);
  if (g.count > 0) d.count = g.count;
  d.allow_fewer = g.allow_fewer;
  fs::create_directories(fs::path(out).parent_path());
  generator::GenerationReport report = generator::run_datagen(d);
  std::fputs(generator::format_report(report, d.out).c_str(), stderr);
}

Json generated_data_fingerprint(const GeneratedDataConfig& g) {
  return fingerprint_of(Json{{"generate", generated_config_json(g)}}, {"generate.config"}, {});
}

fs::path generated_fingerprint_file(const fs::path& dataset) {
  return fs::path(dataset).replace_extension(".fingerprint.json");
}

// A generated dataset at `path` (<out>/data/generated*.json), made once and reused while its
// generator settings stay the same. With `report_only` nothing is generated ("" when absent).
std::string prepare_generated(const GeneratedDataConfig& g,
                              const fs::path& path,
                              const ReuseContext& ctx,
                              bool report_only) {
  if (g.config.empty()) return "";
  if (report_only && !fs::exists(path)) return "";
  const Json fingerprint = generated_data_fingerprint(g);
  const fs::path file = generated_fingerprint_file(path);
  const Reuse reuse =
      check_reuse(reusable(file, fs::exists(path), "the generated dataset " + path.string(), ctx),
                  fingerprint, ctx.retrain && !report_only);
  if (reuse != Reuse::kReuse) {
    generate_data(g, path.string());
    write_fingerprint(file, fingerprint);
  }
  return path.string();
}

// A from-scratch model folder for `architecture`: the architecture config with the vocabulary's
// size as config.json, beside a DeBERTa-v3-style vocabulary trained on the training split and
// the generated data (never the test split). Made once per architecture and reused while those
// stay the same (its fingerprint.json).
std::string prepare_scratch_model(const ExperimentConfig& config,
                                  const std::string& architecture,
                                  const std::string& train_split,
                                  const std::string& generated,
                                  const fs::path& out_dir,
                                  const ReuseContext& ctx) {
  const fs::path dir = out_dir / "scratch" / fs::path(architecture).stem();
  const Json fingerprint =
      fingerprint_of(Json{{"architecture", architecture},
                          {"vocabulary", {{"size", config.vocabulary.size}}},
                          {"data", {{"train", train_split}, {"generated", generated}}}},
                     {"architecture", "data.train", "data.generated"}, {});
  const Reuse reuse =
      check_reuse(reusable(dir / "fingerprint.json", fs::exists(dir / "config.json"),
                           "the from-scratch vocabulary in " + dir.string(), ctx),
                  fingerprint, ctx.retrain);
  if (reuse == Reuse::kReuse) return (dir / "config.json").string();
  fs::remove_all(dir);
  std::vector<std::string> texts;
  auto add_texts = [&texts](const std::vector<PairRecord>& pairs) {
    for (const PairRecord& p : pairs) {
      texts.push_back(p.premise);
      texts.push_back(p.hypothesis);
    }
  };
  add_texts(read_pairs_tsv(train_split));
  if (!generated.empty()) add_texts(data::read_pairs_file(generated));
  model::DebertaV3VocabOptions vo;
  vo.vocab_size = config.vocabulary.size;
  Progress progress("vocabulary", 1);
  const model::DebertaV3Vocab vocab = model::train_deberta_v3_vocab(texts, dir, vo);
  progress.finish(fmt::format("{} pieces from {} sentences", vocab.pieces, vocab.sentences));
  Json arch = read_json_file(architecture);
  if (!arch.is_object()) throw UserError(architecture + ": expected a JSON object");
  arch["vocab_size"] = vocab.size;
  write_file_atomic(dir / "config.json", arch.dump(2) + "\n");
  write_fingerprint(dir / "fingerprint.json", fingerprint);
  return (dir / "config.json").string();
}

std::vector<PairRecord> filter_train_pairs(const std::vector<PairRecord>& train,
                                           const TrainDataFilter& filter,
                                           long long seed,
                                           const std::string& generated,
                                           const std::string& system_generated) {
  std::vector<PairRecord> kept;
  for (const auto& p : train) {
    const bool cf = eval::is_counterfactual_pair(p);
    if (filter.exclude == TrainExclusion::kCounterfactual && cf) continue;
    if (filter.exclude == TrainExclusion::kRoboFail && !cf) continue;
    if (cf && !filter.families.empty()) {
      const std::string fam = data::failure_family(p.task_id).value_or("");
      if (std::find(filter.families.begin(), filter.families.end(), fam) == filter.families.end()) {
        continue;
      }
    }
    kept.push_back(p);
  }
  std::vector<std::string> extras = filter.add;
  if (filter.add_generated) {
    if (generated.empty()) throw UserError("train_data.add_generated: no generated dataset");
    extras.push_back(generated);
  }
  if (!filter.generate.config.empty()) {
    if (system_generated.empty()) throw UserError("train_data.generate: no generated dataset");
    extras.push_back(system_generated);
  }
  for (const auto& extra : extras) {
    auto more = data::read_pairs_file(extra);
    kept.insert(kept.end(), more.begin(), more.end());
  }
  if (filter.fraction < 1.0 && !kept.empty()) {
    // A stratified sample, as train_test_split(kept, train_size=fraction, stratify=labels).
    std::vector<std::string> labels;
    for (const auto& p : kept) labels.push_back(p.label);
    auto idx = data::stratified_train_test_split(labels, 1.0 - filter.fraction,
                                                 static_cast<uint32_t>(seed));
    std::vector<PairRecord> sample;
    for (size_t i : idx.train) sample.push_back(kept[i]);
    kept = std::move(sample);
  }
  if (kept.empty()) throw UserError("train_data filter keeps no training pairs");
  return kept;
}

void check_generator_keeps_unseen_out(const std::string& generator_config,
                                      const std::vector<std::string>& unseen_task_types,
                                      const std::string& where) {
  const generator::GeneratorConfig g = generator::read_generator_config(generator_config);
  const std::vector<generator::TaskSpec> library = generator::read_generator_library(g);
  std::vector<std::string> leaked;
  for (const generator::TaskSpec* t : generator::selected_tasks(g, library)) {
    if (std::find(unseen_task_types.begin(), unseen_task_types.end(), t->name) !=
        unseen_task_types.end()) {
      leaked.push_back(t->name);
    }
  }
  if (leaked.empty()) return;
  throw UserError(fmt::format(
      "{}: generator config {} draws the task type(s) {}, which the evaluated `unseen` subset "
      "(Table IV) holds out; add them to its \"exclude_task_types\" (unseen task types must "
      "never be trained on)",
      where, generator_config, fmt::join(leaked, ", ")));
}

data::UnseenTaskTypes experiment_unseen_task_types(const ExperimentConfig& config) {
  if (config.data.split_dir.empty()) {
    // rf/cf: the experiment makes the split, so its setting (default the paper's) is the split's.
    data::UnseenTaskTypes u;
    u.types = config.data.unseen_task_types.value_or(data::kPaperUnseenTaskTypes);
    u.source = config.data.unseen_task_types ? "data.unseen_task_types"
                                             : "the paper's three (data.unseen_task_types unset)";
    u.paper = u.types == data::kPaperUnseenTaskTypes;
    return u;
  }
  const fs::path dir = resolve_data_path(config.data.split_dir, "");
  return data::resolve_unseen_task_types((dir / "test.csv").string(), config.data.unseen_task_types,
                                         "data.unseen_task_types");
}

}  // namespace cohex::pipeline
