// `cohex experiment` end to end: the paper's five rows with the tiny Hugging Face
// fixtures standing in for the checkpoints, on the authors' split: two zero-shot systems, three
// fine-tuned ones over two seeds, the rule checker's row, one system whose checkpoint is
// absent; and the paper's own configs/paper/all.json with no checkpoints at all, which must list
// every system as skipped.

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/pair_record.h"
#include "pipeline/run_fingerprint.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

int count_of(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t pos = text.find(needle); pos != std::string::npos;
       pos = text.find(needle, pos + needle.size())) {
    ++n;
  }
  return n;
}

TEST(ExperimentIntegration, TinyFixturesRunEndToEnd) {
  const fs::path config = testing::source_dir() / "tests/testdata/experiment-tiny.json";
  const fs::path out = testing::make_temp_dir("experiment-it") / "tiny";
  testing::coexp_dir();  // the split is the authors' (fails the test when absent)
  auto r = run_cohex("--threads 2 experiment " + shell_quote(config.string()) + " --models-dir " +
                     shell_quote(testing::fixtures_dir().string()) + " --out " +
                     shell_quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The absent system is named with its hub id and the folder to download it to.
  EXPECT_NE(r.output.find("SKIPPED"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("example/not-downloaded"), std::string::npos) << r.output;

  const std::string md = read_file(out / "results.md");
  for (const char* table : {"Table I ", "Table II ", "Table III ", "Table IV "}) {
    EXPECT_NE(md.find(std::string("## ") + table), std::string::npos) << table << "\n" << md;
  }
  for (const char* name :
       {"RoBERTa-large-MNLI", "DeBERTa-v3-base-NLI", "DeBERTa-v3-base", "BERT", "Ours",
        "Not downloaded", "| Rules | cohex (rules) |", "Rules: the rule checker read "}) {
    EXPECT_NE(md.find(name), std::string::npos) << name;
  }
  EXPECT_NE(md.find("## Skipped systems"), std::string::npos);
  EXPECT_NE(md.find("example/not-downloaded"), std::string::npos);
  // Fine-tuned rows are mean ± std over the two seeds.
  EXPECT_GT(count_of(md, "±"), 0) << md;

  const Json results = parse_json(read_file(out / "results.json"), "results.json");
  ASSERT_TRUE(results.contains("systems")) << results.dump(2);
  const Json& systems = results["systems"];
  ASSERT_EQ(systems.size(), 7u);
  std::set<std::string> skipped;
  for (const Json& s : systems) {
    const std::string name = s.at("name").get<std::string>();
    if (s.value("skipped", false)) {
      skipped.insert(name);
      continue;
    }
    const size_t want_runs = s.at("mode") == "fine-tune" ? 2u : 1u;
    ASSERT_EQ(s.at("runs").size(), want_runs) << name;
    for (const Json& run : s.at("runs")) {
      const fs::path dir = run.get<std::string>();
      const Json report =
          parse_json(read_file(dir / "eval" / "report.json"), (dir / "report.json").string());
      EXPECT_EQ(report["subsets"]["all"]["n"], 364) << name;
      EXPECT_EQ(report["subsets"]["plan"]["n"], 180) << name;
      EXPECT_EQ(report["subsets"]["observation"]["n"], 184) << name;
      EXPECT_EQ(report["subsets"]["unseen"]["n"], 80) << name;
      const double f1 = report["subsets"]["all"]["macro_f1"].get<double>();
      EXPECT_GE(f1, 0.0);
      EXPECT_LE(f1, 1.0);
      if (s.at("mode") == "fine-tune") {
        EXPECT_TRUE(fs::exists(dir / "train" / "best" / "model.safetensors")) << dir;
        EXPECT_TRUE(fs::exists(dir / "train" / "train_log.jsonl")) << dir;
        // Each training's wall time, kept beside the run and in results.json.
        EXPECT_GT(read_json_file((dir / "timing.json").string()).at("train_s").get<double>(), 0)
            << dir;
      }
    }
    if (s.at("mode") == "fine-tune") {
      ASSERT_TRUE(s.contains("train_seconds")) << name;
      EXPECT_EQ(s.at("train_seconds").size(), want_runs) << name;
    }
  }
  EXPECT_NE(md.find("## Wall time of the training runs"), std::string::npos) << md;
  // Every row against the first that ran, with paired bootstrap CIs.
  EXPECT_NE(md.find("## Effect against "), std::string::npos) << md;
  EXPECT_NE(md.find("| System | Δ Table I | Δ Table IV |"), std::string::npos) << md;
  int effects = 0;
  for (const Json& s : systems) {
    if (!s.contains("effect")) continue;
    ++effects;
    EXPECT_TRUE(s.at("effect").at("all").contains("ci95")) << s.dump();
    EXPECT_TRUE(s.at("effect").at("unseen").contains("delta_macro_f1")) << s.dump();
  }
  EXPECT_EQ(effects, 5);  // seven systems: one skipped, one the reference
  EXPECT_NE(md.find("| Ours | 2 of 2 | "), std::string::npos) << md;
  EXPECT_EQ(skipped, std::set<std::string>{"Not downloaded"});
  EXPECT_TRUE(fs::exists(out / "run_info.json"));

  // "Ours" trains on a dataset generated for it alone; `novel` excludes the test pairs
  // of the training split (91 of 364) and of every generated dataset, the same for every row.
  EXPECT_TRUE(fs::exists(out / "data" / "generated-ours.json"));
  for (const char* heading :
       {"## `novel`", "## `source:robofail` (n = 111)", "## `source:counterfactual` (n = 253)",
        "## Counterfactual test pairs by failure family"}) {
    EXPECT_NE(md.find(heading), std::string::npos) << heading << "\n" << md;
  }
  long long novel_n = -1;
  for (const Json& s : systems) {
    if (s.value("skipped", false)) continue;
    const long long n = s.at("subsets").at("novel").at("n").get<long long>();
    if (novel_n < 0) novel_n = n;
    EXPECT_EQ(n, novel_n) << s.at("name");
  }
  EXPECT_GT(novel_n, 200);
  EXPECT_LE(novel_n, 364 - 91);

  // --report-only rewrites the results from the finished runs and trains nothing; with one
  // seed's training gone, that seed is named as unfinished and the row keeps the other.
  fs::remove_all(out / "runs" / "bert" / "seed-1");
  auto again = run_cohex("--threads 2 experiment " + shell_quote(config.string()) +
                         " --models-dir " + shell_quote(testing::fixtures_dir().string()) +
                         " --out " + shell_quote(out.string()) + " --report-only");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_FALSE(fs::exists(out / "runs" / "bert" / "seed-1" / "train"));
  const std::string md2 = read_file(out / "results.md");
  EXPECT_NE(md2.find("BERT: seed(s) 1 not finished yet"), std::string::npos) << md2;
  // The reused runs report the time of the run that trained them.
  EXPECT_NE(md2.find("| Ours | 2 of 2 | "), std::string::npos) << md2;
  EXPECT_NE(md2.find("| BERT | 1 of 1 | "), std::string::npos) << md2;
  const Json results2 = parse_json(read_file(out / "results.json"), "results.json");
  for (const Json& s : results2["systems"]) {
    if (s.at("name") == "BERT") EXPECT_EQ(s.at("runs").size(), 1u);
    if (s.at("name") == "Ours") EXPECT_EQ(s.at("runs").size(), 2u);
  }
}

// --init runs systems whose hub checkpoint is absent from another model folder, and
// every table and results.json say which rows it replaced; without it they are skipped, and a
// folder that is no model is refused before anything runs.
TEST(ExperimentIntegration, InitReplacesMissingCheckpoints) {
  const fs::path config = testing::source_dir() / "tests/testdata/experiment-init.json";
  const fs::path tmp = testing::make_temp_dir("experiment-init");
  testing::coexp_dir();
  const std::string base = "--threads 2 experiment " + shell_quote(config.string()) +
                           " --models-dir " + shell_quote((tmp / "models").string());
  auto dry = run_cohex(base + " --dry-run --out " + shell_quote((tmp / "dry").string()));
  ASSERT_EQ(dry.exit_code, 0) << dry.output;
  EXPECT_EQ(count_of(dry.output, "SKIPPED"), 2) << dry.output;

  auto bad = run_cohex(base + " --init " + shell_quote(tmp.string()) + " --out " +
                       shell_quote((tmp / "bad").string()));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--init " + tmp.string() + ": not a model folder"), std::string::npos)
      << bad.output;
  EXPECT_FALSE(fs::exists(tmp / "bad"));

  const fs::path init = testing::fixtures_dir() / "deberta-v3-tiny";
  const fs::path out = tmp / "out";
  auto r = run_cohex(base + " --init " + shell_quote(init.string()) + " --out " +
                     shell_quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("SKIPPED"), std::string::npos) << r.output;
  const std::string md = read_file(out / "results.md");
  const std::string init_dir = fs::absolute(init).lexically_normal().string();
  // Both rows of each of the five tables name the init; the notes say what it replaced.
  EXPECT_EQ(count_of(md, "; init " + init_dir), 2 * 5) << md;
  EXPECT_NE(md.find("Ours: started from " + init_dir +
                    " (--init) instead of MoritzLaurer/DeBERTa-v3-base-mnli-fever-anli"),
            std::string::npos)
      << md;
  const Json results = parse_json(read_file(out / "results.json"), "results.json");
  ASSERT_EQ(results["systems"].size(), 2u);
  for (const Json& s : results["systems"]) {
    EXPECT_FALSE(s.value("skipped", false)) << s.dump(2);
    EXPECT_EQ(s.value("init", ""), init_dir) << s.dump(2);
    EXPECT_EQ(s.value("hub_id", ""), "MoritzLaurer/DeBERTa-v3-base-mnli-fever-anli");
  }
  const Json info = parse_json(read_file(out / "run_info.json"), "run_info.json");
  EXPECT_NE(info.dump().find("--init"), std::string::npos) << info.dump(2);
  // The folder's runs started from the init: continuing it from another checkpoint is refused.
  const fs::path other = testing::fixtures_dir() / "bert-tiny";
  auto mixed = run_cohex(base + " --init " + shell_quote(other.string()) + " --out " +
                         shell_quote(out.string()));
  EXPECT_EQ(mixed.exit_code, 2) << mixed.output;
  EXPECT_NE(mixed.output.find("give another --out"), std::string::npos) << mixed.output;
}

// A configuration whose training data holds a task type of the evaluated
// `unseen` subset is refused with a clear error — before anything runs for a generator that can
// draw one (a dry run included), and before training for an added file that holds one.
TEST(ExperimentIntegration, UnseenTaskTypesInTrainingDataAreRefused) {
  const fs::path tmp = testing::make_temp_dir("experiment-unseen");
  testing::coexp_dir();
  const std::string system =
      R"("name": "Leaky", "model": "deberta-v3-tiny", "mode": "fine-tune", "recipe": ")" +
      (testing::source_dir() / "configs/train/paper.json").string() +
      R"(", "set": ["train.epochs=1"])";
  auto run = [&](const std::string& name, const std::string& extra, const std::string& flags) {
    const fs::path config = tmp / (name + ".json");
    write_file_atomic(config, R"({"name": ")" + name +
                                  R"(", "data": {"split_dir": "coexp:preprocessed"}, )" + extra);
    return run_cohex("experiment " + shell_quote(config.string()) + " --models-dir " +
                     shell_quote(testing::fixtures_dir().string()) + " --out " +
                     shell_quote((tmp / ("out-" + name)).string()) + flags);
  };
  // all-tasks.json draws all ten RoboFail task types, the unseen three among them.
  const std::string all_tasks = (testing::source_dir() / "configs/datagen/all-tasks.json").string();
  auto r = run("gen",
               R"("generate": {"config": ")" + all_tasks + R"(", "count": 10}, "systems": [{)" +
                   system + R"(, "train_data": {"add_generated": true}}]})",
               " --dry-run");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  for (const char* s : {"make salad", "warm water", "store egg", "exclude_task_types"}) {
    EXPECT_NE(r.output.find(s), std::string::npos) << s << "\n" << r.output;
  }
  r = run("own",
          R"("systems": [{)" + system + R"(, "train_data": {"generate": {"config": ")" + all_tasks +
              R"("}}}]})",
          " --dry-run");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("train_data.generate"), std::string::npos) << r.output;

  // An added training file with a "make salad" pair: refused before any training step.
  const fs::path leaky = tmp / "leaky.tsv";
  write_file_atomic(leaky,
                    "task_id\ttask_type\tpremise_type\tpremise\thypothesis\tlabel\n"
                    "makeSalad-1_gt_exp\tmake salad\tplan\tTo make salad, robot has this plan - "
                    "x.\tIt failed.\tN\n");
  r = run(
      "add",
      R"("systems": [{)" + system + R"(, "train_data": {"add": [")" + leaky.string() + R"("]}}]})",
      "");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("1 of \"make salad\""), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp / "out-add" / "runs" / "leaky" / "seed-0" / "train"));
}

TEST(ExperimentIntegration, PaperConfigWithoutCheckpointsListsEverySystemAsSkipped) {
  const fs::path config = testing::source_dir() / "configs/paper/all.json";
  const fs::path tmp = testing::make_temp_dir("experiment-skip");
  const fs::path models = tmp / "models";
  fs::create_directories(models);
  auto r =
      run_cohex("experiment " + shell_quote(config.string()) + " --models-dir " +
                shell_quote(models.string()) + " --out " + shell_quote((tmp / "out").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* hub :
       {"FacebookAI/roberta-large-mnli", "MoritzLaurer/DeBERTa-v3-base-mnli-fever-anli",
        "microsoft/deberta-v3-base", "bert-base-uncased"}) {
    EXPECT_NE(r.output.find(hub), std::string::npos) << hub << "\n" << r.output;
  }
  EXPECT_EQ(count_of(r.output, "SKIPPED"), 5) << r.output;
  EXPECT_NE(r.output.find((models / "roberta-large-mnli").string()), std::string::npos) << r.output;
  // Nothing ran, and the results say so.
  EXPECT_FALSE(fs::exists(tmp / "out" / "runs"));
  const std::string md = read_file(tmp / "out" / "results.md");
  EXPECT_NE(md.find("## Skipped systems"), std::string::npos) << md;
}

// --jobs N trains an experiment's runs as `cohex train` processes side by side: the same
// weights and predictions as one process training them in turn, each run's progress in its
// train.log, and a rerun reuses what the jobs trained.
TEST(ExperimentIntegration, JobsTrainWhatOneProcessTrains) {
  const fs::path config = testing::source_dir() / "tests/testdata/experiment-tiny-jobs.json";
  const fs::path tmp = testing::make_temp_dir("experiment-jobs");
  const std::string base = "experiment " + shell_quote(config.string()) + " --models-dir " +
                           shell_quote(testing::fixtures_dir().string());
  // One thread per training either way: --threads 2 shared out over two jobs.
  auto one = run_cohex("--threads 1 " + base + " --out " + shell_quote((tmp / "one").string()));
  ASSERT_EQ(one.exit_code, 0) << one.output;
  auto jobs =
      run_cohex("--threads 2 " + base + " --jobs 2 --out " + shell_quote((tmp / "jobs").string()));
  ASSERT_EQ(jobs.exit_code, 0) << jobs.output;
  EXPECT_NE(jobs.output.find("4 training(s), 2 at once (1 thread(s) each)"), std::string::npos)
      << jobs.output;
  EXPECT_EQ(count_of(jobs.output, "experiment: trained "), 4) << jobs.output;
  for (const char* system : {"deberta-v3-base", "bert"}) {
    for (const char* seed : {"seed-0", "seed-1"}) {
      const fs::path a = tmp / "one" / "runs" / system / seed;
      const fs::path b = tmp / "jobs" / "runs" / system / seed;
      EXPECT_EQ(read_file(a / "train" / "best" / "model.safetensors"),
                read_file(b / "train" / "best" / "model.safetensors"))
          << system << " " << seed;
      EXPECT_EQ(read_file(a / "eval" / "predictions.jsonl"),
                read_file(b / "eval" / "predictions.jsonl"))
          << system << " " << seed;
      EXPECT_FALSE(fs::exists(a / "train.log"));
      EXPECT_NE(read_file(b / "train.log").find("val macro-F1"), std::string::npos) << b;
      EXPECT_GT(read_json_file((b / "timing.json").string()).at("train_s").get<double>(), 0);
    }
  }
  // The tables are the same (the wall-time section aside).
  const auto tables = [](const std::string& md) { return md.substr(0, md.find("## Wall time")); };
  EXPECT_EQ(tables(read_file(tmp / "one" / "results.md")),
            tables(read_file(tmp / "jobs" / "results.md")));
  auto again =
      run_cohex("--threads 2 " + base + " --jobs 2 --out " + shell_quote((tmp / "jobs").string()));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(count_of(again.output, "experiment: training "), 0) << again.output;
  EXPECT_EQ(count_of(again.output, "reusing finished training"), 4) << again.output;
}

// A rerun into the same --out reuses a run only when its fingerprint (the resolved training
// config, its data and init by content, the cohex version) matches the configuration it reports
// the run under; anything else is refused, naming what changed, or made again with --retrain.
// And what an experiment prints: its tables on stdout, each run announced on stderr, --set
// reaching every fine-tuned run.
// One fine-tuned system with the tiny DeBERTa-v3 fixture on a small split of its own (the first
// pairs of the authors' training and validation files, their whole test file): a few seconds of
// training. It trains on the split's pairs and a dataset generated for it with a seed.
class StaleRuns {
 public:
  StaleRuns() : dir_(testing::make_temp_dir("stale-runs")) {
    const fs::path authors = testing::coexp_dir() / "preprocessed";
    fs::create_directories(split());
    for (const auto& [name, n] : {std::pair{"train.csv", 80}, {"val.csv", 20}}) {
      std::vector<PairRecord> pairs = read_pairs_tsv((authors / name).string());
      pairs.resize(n);
      write_pairs_tsv((split() / name).string(), pairs);
    }
    // The test file as it is, so that Table IV's task types are the authors' (by its hash).
    fs::copy_file(authors / "test.csv", split() / "test.csv");
    system_ = {{"name", "Ours"},
               {"model", (testing::fixtures_dir() / "deberta-v3-tiny").string()},
               {"mode", "fine-tune"},
               {"recipe", (testing::source_dir() / "configs/train/paper.json").string()},
               {"max_length", 48},
               {"set", {"train.epochs=1", "train.learning_rate=1e-3"}},
               {"train_data",
                {{"generate",
                  {{"config", (testing::source_dir() / "configs/datagen/paper-cf.json").string()},
                   {"count", 5},
                   {"seed", 1}}}}}};
  }
  fs::path split() const { return dir_ / "split"; }
  fs::path out() const { return dir_ / "out"; }
  fs::path run_dir() const { return out() / "runs" / "ours" / "seed-0"; }
  Json& system() { return system_; }

  testing::CommandResult run(const std::string& flags = "") {
    const Json config = {{"name", "stale"},
                         {"data", {{"split_dir", split().string()}}},
                         {"seeds", {0}},
                         {"bootstrap_samples", 0},
                         {"systems", {system_}}};
    write_file_atomic(dir_ / "exp.json", config.dump(2));
    return run_cohex("--threads 2 experiment " + shell_quote((dir_ / "exp.json").string()) +
                     " --out " + shell_quote(out().string()) + flags);
  }
  Json fingerprint() const { return read_json_file((run_dir() / "fingerprint.json").string()); }

 private:
  fs::path dir_;
  Json system_;
};

TEST(TrustAtTheSeams, StaleRunsAreNeverReportedUnderANewConfiguration) {
  StaleRuns e;
  auto first = e.run();
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_EQ(e.fingerprint().at("train.learning_rate"), 0.001);
  const std::string results = read_file(e.out() / "results.md");
  // results.md names the run's fingerprint; results.json holds it whole.
  EXPECT_NE(results.find(pipeline::fingerprint_id(e.fingerprint())), std::string::npos) << results;
  const Json json = read_json_file((e.out() / "results.json").string());
  EXPECT_EQ(json.at("systems").at(0).at("fingerprints").at(0), e.fingerprint());

  // Unchanged: reused.
  auto same = e.run();
  ASSERT_EQ(same.exit_code, 0) << same.output;
  EXPECT_EQ(count_of(same.output, "reusing finished training"), 1) << same.output;

  // One setting changed at a time: refused (naming old → new and --retrain), results untouched;
  // with --retrain trained again, never reused.
  const auto refused_then_retrained = [&](const std::string& key, const std::string& change) {
    SCOPED_TRACE(key);
    const Json before = e.fingerprint();
    const std::string reported = read_file(e.out() / "results.md");
    auto refused = e.run();
    EXPECT_EQ(refused.exit_code, 2) << refused.output;
    EXPECT_NE(refused.output.find(key + ": "), std::string::npos) << refused.output;
    EXPECT_NE(refused.output.find(change), std::string::npos) << refused.output;
    EXPECT_NE(refused.output.find("--retrain"), std::string::npos) << refused.output;
    EXPECT_EQ(refused.output.find("reusing finished training"), std::string::npos);
    EXPECT_EQ(read_file(e.out() / "results.md"), reported);
    auto retrained = e.run(" --retrain");
    ASSERT_EQ(retrained.exit_code, 0) << retrained.output;
    EXPECT_EQ(retrained.output.find("reusing finished training"), std::string::npos)
        << retrained.output;
    EXPECT_NE(retrained.output.find("experiment: Ours seed 0 (1 of 1): training"),
              std::string::npos)
        << retrained.output;
    EXPECT_NE(e.fingerprint(), before);
    EXPECT_NE(read_file(e.out() / "results.md"), reported);  // the row reports the new run
  };

  e.system()["set"] = {"train.epochs=1", "train.learning_rate=2e-3"};
  refused_then_retrained("train.learning_rate", "0.001 → 0.002");
  EXPECT_EQ(e.fingerprint().at("train.learning_rate"), 0.002);
  const Json trained = read_json_file((e.run_dir() / "train" / "run_info.json").string());
  EXPECT_EQ(trained.at("config").at("train").at("learning_rate"), 0.002);

  // The data file's content, at the same path: one training pair fewer.
  const fs::path train = e.split() / "train.csv";
  std::vector<PairRecord> pairs = read_pairs_tsv(train.string());
  pairs.pop_back();
  write_pairs_tsv(train.string(), pairs);
  refused_then_retrained("data.train", "sha256:");

  // The init: another model folder.
  e.system()["model"] = (testing::fixtures_dir() / "bert-tiny").string();
  refused_then_retrained("model.init", "sha256:");

  // The seed of the system's generated dataset.
  e.system()["train_data"]["generate"]["seed"] = 2;
  refused_then_retrained("generate.seed", "1 → 2");

  // An interrupted training whose configuration changed would resume the wrong run: refused.
  fs::remove(e.run_dir() / "train" / "metrics.json");
  e.system()["set"] = {"train.epochs=1", "train.learning_rate=3e-3"};
  auto interrupted = e.run();
  EXPECT_EQ(interrupted.exit_code, 2) << interrupted.output;
  EXPECT_NE(interrupted.output.find("train.learning_rate: 0.002 → 0.003"), std::string::npos)
      << interrupted.output;
  // A run from before fingerprints: refused, never taken for this configuration's.
  e.system()["set"] = {"train.epochs=1", "train.learning_rate=2e-3"};
  fs::remove(e.run_dir() / "fingerprint.json");
  auto unknown = e.run();
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("no fingerprint recorded"), std::string::npos) << unknown.output;
  EXPECT_NE(unknown.output.find("--retrain"), std::string::npos) << unknown.output;
}

TEST(TrustAtTheSeams, ExperimentPrintsItsTablesAndAnnouncesEachRun) {
  StaleRuns e;
  e.system()["train_data"] = Json::object();
  auto r = e.run(" --set train.weight_decay=0.05");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* table : {"## Table I ", "## Table II ", "## Table III ", "## Table IV "}) {
    EXPECT_NE(r.output.find(table), std::string::npos) << table << "\n" << r.output;
  }
  EXPECT_NE(r.output.find("experiment: Ours seed 0 (1 of 1): training"), std::string::npos)
      << r.output;
  // --set reaches the run, after the system's own "set".
  EXPECT_EQ(e.fingerprint().at("train.weight_decay"), 0.05);
  const Json info = read_json_file((e.run_dir() / "train" / "run_info.json").string());
  EXPECT_EQ(info.at("config").at("train").at("weight_decay"), 0.05);
  const Json results = read_json_file((e.out() / "results.json").string());
  EXPECT_EQ(results.at("config").at("set"), Json::array({"train.weight_decay=0.05"}));
  // A rerun without it is another configuration.
  auto without = e.run();
  EXPECT_EQ(without.exit_code, 2) << without.output;
  EXPECT_NE(without.output.find("train.weight_decay: 0.05 → 0.02"), std::string::npos)
      << without.output;
  auto again = e.run(" --set train.weight_decay=0.05");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("experiment: Ours seed 0 (1 of 1): reusing finished training"),
            std::string::npos)
      << again.output;
}

}  // namespace
}  // namespace cohex
