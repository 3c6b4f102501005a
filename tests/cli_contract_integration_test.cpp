// The command-line contract. Each test runs a command as a user would and checks
// the exit status, the message and the files left on disk (nothing deleted, no temporary left
// behind). The test suites are its six parts, so `ctest -R <Item>` runs one of them:
//
//   1. OneOutputFolderRule.*           (this file) every command that writes a folder (split,
//      explain, eval, train, export, experiment, quickstart) creates it, or replaces it only when
//      it holds a previous output of the same command; `.`, its parents and an input's own
//      folder are refused even with --force.
//   2. DatagenWritesWhatExplainAccepts.* (explain/episode_reader_integration_test.cpp: 5,000
//      generated episodes) and ReadmeExamples.* (tests/readme_examples_integration_test.cpp:
//      every command of README.md and docs/ as written, the explain example among them).
//   3. OnePairsAndPredictionsFormat.*  (this file: JSONL and both TSVs for every command;
//      tests/predict_integration_test.cpp: predict's output is eval's input).
//   4. ErrorsPointTheRightWay.*        (this file: lengths against the model's positions, a bad
//      init leaves no folder, --dry-run reads what the run reads, split's swapped files and
//      unknown task types); "is a directory", commas, a BOM, invalid UTF-8:
//      core/pair_record_test.cpp, core/file_util_test.cpp.
//   5. Interrupts.*                    (tests/interrupt_integration_test.cpp: experiment,
//      quickstart); train: ResumeTest.InterruptedRunStopsAtASafePointAndResumes.
//   6. Consistency.*                   (this file: global flags after the subcommand and -q,
//      empty subsets, --minutes 0, a folder without config.json); the deprecated
//      `split --unseen-tasks`: data/split_integration_test.cpp; bench --mode infer --json:
//      train/bench_test.cpp; quickstart citing its temporary folder:
//      pipeline/quickstart_integration_test.cpp.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>
#include <vector>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/output_dir.h"
#include "core/pair_record.h"
#include "tests/command.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

std::string q(const fs::path& p) { return shell_quote(p.string()); }

fs::path model_fixture() { return testing::fixtures_dir() / "deberta-v3-tiny"; }

// Every file under `dir` with its content: what "nothing changed" is compared on.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    files[rel] = e.is_regular_file() ? read_file(e.path()) : std::string("<dir>");
  }
  return files;
}

// The inputs every command reads, laid out once per process in one folder (`in`), so that a
// test can aim a command's output at the folder that holds its inputs.
struct Inputs {
  fs::path in;            // holds every file below
  fs::path rf, cf;        // the authors' datasets (copies)
  fs::path test_csv;      // the authors' test split (copy)
  fs::path predictions;   // one {"label"} line per test_csv row
  fs::path episodes;      // datagen --episodes output
  fs::path model;         // copy of the tiny DeBERTa-v3 fixture
  fs::path train_config;  // a train config reading test_csv
  fs::path experiment;    // an experiment config reading test_csv's folder
  fs::path quickstart;    // configs/quickstart.json with absolute paths
  fs::path pretrain;      // a pretrain config reading train.csv from the model's folder
  fs::path recipe;        // a recipe config over `in` as its split
};

const Inputs& inputs() {
  static Inputs in;
  if (!in.in.empty()) return in;
  in.in = testing::make_temp_dir("cli-contract-inputs") / "in";
  fs::create_directories(in.in);
  const fs::path coexp = testing::coexp_dir();
  in.rf = in.in / "RoboFail_generated_w_SRL.json";
  in.cf = in.in / "CounterFactual_generated.json";
  fs::copy_file(coexp / "RoboFail_generated_w_SRL.json", in.rf);
  fs::copy_file(coexp / "CounterFactual_generated.json", in.cf);
  in.test_csv = in.in / "test.csv";
  fs::copy_file(coexp / "preprocessed/test.csv", in.test_csv);
  for (const char* f : {"train.csv", "val.csv"}) {
    fs::copy_file(coexp / "preprocessed" / f, in.in / f);
  }
  std::string preds;
  const std::string tsv = read_file(in.test_csv);
  const size_t rows = static_cast<size_t>(std::count(tsv.begin(), tsv.end(), '\n')) - 1;
  for (size_t i = 0; i < rows; ++i) preds += "{\"label\": \"N\"}\n";
  in.predictions = in.in / "predictions.jsonl";
  write_file_atomic(in.predictions, preds);
  in.episodes = in.in / "episodes.json";
  auto r = run_cohex("-q datagen --config " +
                     q(testing::source_dir() / "configs/datagen/paper-cf.json") +
                     " --episodes --count 4 --seed 11 --out " + q(in.episodes));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  in.model = in.in / "model";
  fs::copy(model_fixture(), in.model, fs::copy_options::recursive);

  Json train = read_json_file((testing::source_dir() / "configs/train/paper.json").string());
  train["model"]["init"] = in.model.string();
  train["model"]["max_length"] = 64;
  train["data"] = {{"train", (in.in / "train.csv").string()},
                   {"val", (in.in / "val.csv").string()},
                   {"test", ""}};
  train["train"]["epochs"] = 1;
  train["output_dir"] = (in.in / "unused-run").string();
  in.train_config = in.in / "train.json";
  write_file_atomic(in.train_config, train.dump(2));

  Json experiment = {
      {"name", "contract"},
      {"data", {{"split_dir", in.in.string()}}},
      {"seeds", {0}},
      {"systems", {{{"name", "Zero"}, {"model", in.model.string()}, {"mode", "zero-shot"}}}}};
  in.experiment = in.in / "experiment.json";
  write_file_atomic(in.experiment, experiment.dump(2));

  const fs::path configs = testing::source_dir() / "configs";
  Json quick = read_json_file((configs / "quickstart.json").string());
  for (const char* key : {"datagen", "architecture", "recipe"}) {
    quick[key] = (configs / quick[key].get<std::string>()).string();
  }
  in.quickstart = in.in / "quickstart.json";
  write_file_atomic(in.quickstart, quick.dump(2));

  Json pretrain = {{"model", {{"init", in.model.string()}, {"max_length", 64}}},
                   {"corpus", {{"files", {(in.in / "train.csv").string()}}}},
                   {"train", {{"threads", 1}}},
                   {"output_dir", (in.in / "unused-pretrain").string()}};
  in.pretrain = in.in / "pretrain.json";
  write_file_atomic(in.pretrain, pretrain.dump(2));
  Json recipe = {{"name", "contract"},
                 {"split_dir", in.in.string()},
                 {"generate", {{"config", (configs / "datagen/paper-cf.json").string()}}},
                 {"architecture", (in.model / "config.json").string()},
                 {"coherence", in.train_config.string()},
                 {"finetune", in.train_config.string()}};
  in.recipe = in.in / "recipe.json";
  write_file_atomic(in.recipe, recipe.dump(2));
  return in;
}

// One folder-writing command: its arguments up to (not including) the output flag, the flag,
// and what is left after it.
struct Command {
  std::string name;
  std::function<std::string(const std::string& out)> args;  // full argument list for `out`
  std::function<fs::path()> input_folder;                   // a folder that holds one of its inputs
};

std::vector<Command> folder_commands() {
  const Inputs& in = inputs();
  std::vector<Command> c;
  c.push_back({"split",
               [&](const std::string& out) {
                 return "split --rf " + q(in.rf) + " --cf " + q(in.cf) + " --out " + out;
               },
               [&] { return in.in; }});
  c.push_back({"explain",
               [&](const std::string& out) {
                 return "explain --episode " + q(in.episodes) + " --model " + q(in.model) +
                        " --out " + out;
               },
               [&] { return in.in; }});
  c.push_back({"eval",
               [&](const std::string& out) {
                 return "eval --data " + q(in.test_csv) + " --predictions " + q(in.predictions) +
                        " --out " + out;
               },
               [&] { return in.in; }});
  c.push_back({"train",
               [&](const std::string& out) {
                 return "train --config " + q(in.train_config) + " --set output_dir=" + out;
               },
               [&] { return in.in; }});
  c.push_back({"export",
               [&](const std::string& out) {
                 return "export --checkpoint " + q(in.model) + " --out " + out;
               },
               [&] { return in.model; }});
  c.push_back(
      {"experiment",
       [&](const std::string& out) { return "experiment " + q(in.experiment) + " --out " + out; },
       [&] { return in.in; }});
  c.push_back(
      {"vocab",
       [&](const std::string& out) { return "vocab --input " + q(in.test_csv) + " --out " + out; },
       [&] { return in.in; }});
  c.push_back({"pretrain",
               [&](const std::string& out) {
                 return "pretrain --config " + q(in.pretrain) + " --set output_dir=" + out;
               },
               [&] { return in.in; }});
  c.push_back({"recipe",
               [&](const std::string& out) { return "recipe " + q(in.recipe) + " --out " + out; },
               [&] { return in.in; }});
  c.push_back({"quickstart",
               [&](const std::string& out) {
                 return "quickstart --config " + q(in.quickstart) +
                        " --count 100 --epochs 1 --max-train-pairs 20 --no-paper-split --out " +
                        out;
               },
               [&] { return in.in; }});
  return c;
}

// Entries of `dir` that look like a temporary folder or file cohex left behind.
std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp-") != std::string::npos) out.push_back(name);
  }
  return out;
}

// A folder of the user's: a file and a subfolder with a file.
fs::path precious_folder(const fs::path& parent) {
  const fs::path dir = parent / "precious";
  fs::create_directories(dir / "chapters");
  write_file_atomic(dir / "thesis.txt", "my thesis\n");
  write_file_atomic(dir / "chapters" / "one.txt", "chapter one\n");
  return dir;
}

TEST(OneOutputFolderRule, NoCommandReplacesAFolderOfForeignFiles) {
  for (const Command& c : folder_commands()) {
    SCOPED_TRACE(c.name);
    const fs::path parent = testing::make_temp_dir("cli-contract-foreign");
    const fs::path dir = precious_folder(parent);
    const auto before = snapshot(dir);
    auto r = run_cohex(c.args(q(dir)));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(dir.string()), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("thesis.txt"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
    EXPECT_EQ(snapshot(dir), before);
    EXPECT_EQ(leftovers(parent), std::vector<std::string>{});
  }
}

TEST(OneOutputFolderRule, NoCommandWritesIntoTheWorkingDirectoryOrAParent) {
  for (const Command& c : folder_commands()) {
    for (const char* out : {".", ".."}) {
      SCOPED_TRACE(c.name + " --out " + out);
      const fs::path top = testing::make_temp_dir("cli-contract-cwd");
      const fs::path cwd = top / "work";
      fs::create_directories(cwd);
      write_file_atomic(cwd / "keep.txt", "keep\n");
      write_file_atomic(top / "keep-too.txt", "keep\n");
      const auto before = snapshot(top);
      // --force too: these folders are never taken.
      auto r =
          testing::run_command("cd " + q(cwd) + " && " + shell_quote(testing::cohex_program()) +
                               " " + c.args(out) + " --force");
      EXPECT_EQ(r.exit_code, 2) << r.output;
      EXPECT_NE(r.output.find("working directory"), std::string::npos) << r.output;
      EXPECT_EQ(snapshot(top), before);
    }
  }
}

TEST(OneOutputFolderRule, NoCommandWritesOverItsOwnInputsFolder) {
  const fs::path in = inputs().in;
  const auto before = snapshot(in);
  for (const Command& c : folder_commands()) {
    SCOPED_TRACE(c.name);
    const fs::path dir = c.input_folder();
    auto r = run_cohex(c.args(q(dir)) + " --force");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("holds the input"), std::string::npos) << r.output;
    // The folder above the inputs holds them too.
    r = run_cohex(c.args(q(in.parent_path())) + " --force");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(snapshot(in), before);
    EXPECT_EQ(leftovers(in.parent_path()), std::vector<std::string>{});
  }
}

TEST(OneOutputFolderRule, AFileIsNotAnOutputFolder) {
  for (const Command& c : folder_commands()) {
    SCOPED_TRACE(c.name);
    const fs::path file = testing::make_temp_dir("cli-contract-file") / "notes.txt";
    write_file_atomic(file, "notes\n");
    auto r = run_cohex(c.args(q(file)) + " --force");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("is a file"), std::string::npos) << r.output;
    EXPECT_EQ(read_file(file), "notes\n");
  }
}

TEST(OneOutputFolderRule, AnotherCommandsOutputIsRefused) {
  const Inputs& in = inputs();
  const fs::path dir = testing::make_temp_dir("cli-contract-other") / "split";
  auto r = run_cohex("split --rf " + q(in.rf) + " --cf " + q(in.cf) + " --out " + q(dir));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(output_dir_owner(dir), "split");
  const auto before = snapshot(dir);
  r = run_cohex("eval --data " + q(in.test_csv) + " --predictions " + q(in.predictions) +
                " --out " + q(dir));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("output of `cohex split`"), std::string::npos) << r.output;
  EXPECT_EQ(snapshot(dir), before);
}

TEST(OneOutputFolderRule, APreviousOutputOfTheSameCommandIsReplaced) {
  const Inputs& in = inputs();
  const fs::path parent = testing::make_temp_dir("cli-contract-again");
  const fs::path dir = parent / "report";
  const std::string args =
      "eval --data " + q(in.test_csv) + " --predictions " + q(in.predictions) + " --out " + q(dir);
  auto r = run_cohex(args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / kOutputMarker));
  write_file_atomic(dir / "stale.txt", "from before\n");  // part of the old output now
  r = run_cohex(args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "report.json"));
  EXPECT_FALSE(fs::exists(dir / "stale.txt"));  // replaced as a whole
  EXPECT_EQ(leftovers(parent), std::vector<std::string>{});
}

TEST(OneOutputFolderRule, ForceReplacesAFolderOfForeignFiles) {
  const Inputs& in = inputs();
  const fs::path parent = testing::make_temp_dir("cli-contract-force");
  const fs::path dir = precious_folder(parent);
  auto r =
      run_cohex("split --rf " + q(in.rf) + " --cf " + q(in.cf) + " --out " + q(dir) + " --force");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "train.csv"));
  EXPECT_FALSE(fs::exists(dir / "thesis.txt"));
  EXPECT_EQ(output_dir_owner(dir), "split");
  EXPECT_EQ(leftovers(parent), std::vector<std::string>{});
}

TEST(ErrorsPointTheRightWay, TrainWithABadInitLeavesNoOutputFolder) {
  const Inputs& in = inputs();
  const fs::path out = testing::make_temp_dir("cli-contract-train") / "run";
  auto r = run_cohex("train --config " + q(in.train_config) + " --set output_dir=" + q(out) +
                     " --set model.init=" + q(in.in / "no-such-model"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_FALSE(fs::exists(out)) << r.output;
}

// `split` with the two files swapped, or a held-out task type no RoboFail record has,
// used to exit 0; both are errors naming the flag, and nothing is written.
TEST(ErrorsPointTheRightWay, SplitRefusesSwappedFilesAndUnknownTaskTypes) {
  const Inputs& in = inputs();
  const fs::path out = testing::make_temp_dir("cli-contract-split") / "split";
  auto r = run_cohex("split --rf " + q(in.cf) + " --cf " + q(in.rf) + " --out " + q(out));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("swapped"), std::string::npos) << r.output;
  r = run_cohex("split --rf " + q(in.rf) + " --cf " + q(in.cf) + " --out " + q(out) +
                " --unseen-task-types 'make salad,bogus task'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("\"bogus task\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("make salad"), std::string::npos) << r.output;  // the known ones
  EXPECT_FALSE(fs::exists(out));
}

// Global flags after the subcommand, and -q silencing status lines.
TEST(Consistency, GlobalFlagsWorkAfterTheSubcommand) {
  const Inputs& in = inputs();
  const fs::path out = testing::make_temp_dir("cli-contract-flags") / "report";
  auto r = run_cohex("eval --data " + q(in.test_csv) + " --predictions " + q(in.predictions) +
                     " --out " + q(out) + " --threads 1 -q");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "report.json"));
  // -q silences progress and status lines, not the result.
  const fs::path dir = out.parent_path();
  const std::string datagen = "datagen --config " +
                              q(testing::source_dir() / "configs/datagen/paper-cf.json") +
                              " --count 5 --out ";
  r = run_cohex(datagen + q(dir / "loud.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("datagen: 5/5"), std::string::npos) << r.output;
  r = run_cohex(datagen + q(dir / "quiet.json") + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "datagen: wrote 5 of 5 records to " + (dir / "quiet.json").string() + "\n");
}

// A model command without OMP_WAIT_POLICY or OPENBLAS_THREAD_TIMEOUT re-executes itself with
// PASSIVE and 20 (libgomp and OpenBLAS read them once, before main; cli/main.cpp); values the
// user set are kept. (CTest's client sets both for the tests and the commands they run, so this
// is the test that runs one without them.)
TEST(Consistency, ModelCommandsSetIdleThreadsToSleep) {
  const std::string bench = shell_quote(COHEX_BINARY) +
                            " -q bench --arch tiny --batch 1 --seq 8 --steps 1 --mode infer --json";
  auto field = [](const testing::CommandResult& r, const char* name) {
    const auto at = r.output.find('{');
    return at == std::string::npos ? Json() : Json::parse(r.output.substr(at))[name];
  };
  // Each run leaves one variable unset, which the re-execution sets, and keeps the other's value.
  auto omp = testing::run_command("env -u OPENBLAS_THREAD_TIMEOUT OMP_WAIT_POLICY=ACTIVE " + bench);
  ASSERT_EQ(omp.exit_code, 0) << omp.output;
  EXPECT_EQ(field(omp, "omp_wait_policy"), "ACTIVE") << omp.output;
  EXPECT_EQ(field(omp, "openblas_thread_timeout"), "20") << omp.output;
  auto blas = testing::run_command("env -u OMP_WAIT_POLICY OPENBLAS_THREAD_TIMEOUT=8 " + bench);
  ASSERT_EQ(blas.exit_code, 0) << blas.output;
  EXPECT_EQ(field(blas, "omp_wait_policy"), "PASSIVE") << blas.output;
  EXPECT_EQ(field(blas, "openblas_thread_timeout"), "8") << blas.output;
  // `serve` sets only the OpenMP policy: its OpenBLAS workers keep polling between requests. The
  // re-executed server keeps its pid, whose environment is read once it listens.
  const fs::path dir = testing::make_temp_dir("cli-contract-serve-env");
  const std::string log = q(dir / "serve.log");
  auto serve = testing::run_command(
      "env -u OMP_WAIT_POLICY -u OPENBLAS_THREAD_TIMEOUT " + shell_quote(COHEX_BINARY) +
      " serve --port 0 --model " + q(model_fixture()) + " >" + log + " 2>&1 & pid=$!; " +
      "for i in $(seq 600); do grep -q 'listening on' " + log + " && break; sleep 0.1; done; " +
      "tr '\\0' '\\n' </proc/$pid/environ | grep -E "
      "'^(OMP_WAIT_POLICY|OPENBLAS_THREAD_TIMEOUT)='; " +
      "kill $pid; wait $pid");
  EXPECT_EQ(serve.output, "OMP_WAIT_POLICY=PASSIVE\n") << read_file(dir / "serve.log");
}

// An empty subset is reported as such, not as a score of 0.000: two plan pairs of a
// seen task type leave `observation`, `unseen` and `triplet` empty.
TEST(Consistency, EvalSaysWhenASubsetIsEmpty) {
  const fs::path dir = testing::make_temp_dir("cli-contract-empty");
  write_file_atomic(dir / "two.tsv",
                    "task_id\ttask_type\tpremise_type\tpremise\thypothesis\tlabel\n"
                    "a\tboil water\tplan\tP\tH\tE\n"
                    "b\tboil water\tplan\tQ\tH\tN\n");
  write_file_atomic(dir / "two.jsonl", "{\"label\": \"E\"}\n{\"label\": \"C\"}\n");
  auto r = run_cohex("eval --data " + q(dir / "two.tsv") + " --predictions " +
                     q(dir / "two.jsonl") + " --out " + q(dir / "report"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("unseen                 n =    0  (no pairs of this subset in the data)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("plan                   n =    2  accuracy 0.500"), std::string::npos)
      << r.output;
  // report.json says the same: an empty subset has null scores, not 0.
  const Json report = read_json_file((dir / "report" / "report.json").string());
  const Json& unseen = report.at("subsets").at("unseen");
  EXPECT_EQ(unseen.at("n"), 0);
  EXPECT_TRUE(unseen.at("macro_f1").is_null()) << unseen.dump();
  EXPECT_TRUE(unseen.at("per_class").at("E").at("f1").is_null()) << unseen.dump();
  EXPECT_DOUBLE_EQ(report.at("subsets").at("plan").at("accuracy").get<double>(), 0.5);
}

// Lengths are checked against the model's positions before any work. predict
// lowers its default (512) to bert-tiny's 256 positions and says so; train refuses a
// model.max_length its init cannot embed, before creating output_dir.
TEST(ErrorsPointTheRightWay, LengthsAreCheckedAgainstTheModelsPositions) {
  const Inputs& in = inputs();
  const fs::path dir = testing::make_temp_dir("cli-contract-length");
  std::string long_premise;
  for (int i = 0; i < 400; ++i) long_premise += "the robot moved the mug to the sink. ";
  write_file_atomic(dir / "long.jsonl",
                    Json({{"premise", long_premise}, {"hypothesis", "it failed"}}).dump() + "\n");
  const fs::path bert = testing::fixtures_dir() / "bert-tiny";
  auto r = run_cohex("predict --model " + q(bert) + " --data " + q(dir / "long.jsonl") + " --out " +
                     q(dir / "pred.jsonl"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("exceeds the 256 positions"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "pred.jsonl"));

  const fs::path out = dir / "run";
  r = run_cohex("train --config " + q(in.train_config) + " --set output_dir=" + q(out) +
                " --set model.init=" + q(bert) + " --set model.max_length=512");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("model.max_length 512 exceeds the 256 positions"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// One pairs format everywhere. The same labelled pairs as JSON Lines are read
// by eval, data stats, rules and train (by content, whatever the name), and a two-column
// premise/hypothesis TSV by predict; where labels are needed the two-column file is named.
TEST(OnePairsAndPredictionsFormat, OnePairsFormatForEveryCommand) {
  const fs::path dir = testing::make_temp_dir("cli-contract-formats");
  const std::vector<PairRecord> pairs = {
      {"a", "boil water", "plan", "To boil water, robot has this plan - move to pot.",
       "The robot dropped the pot.", "N"},
      {"b", "boil water", "observation", "Robot attempts to pick up pot. Robot sees pot.",
       "The robot failed.", "E"}};
  std::string jsonl;
  for (const PairRecord& p : pairs) {
    jsonl +=
        Json{{"task_id", p.task_id}, {"task_type", p.task_type},   {"premise_type", p.premise_type},
             {"premise", p.premise}, {"hypothesis", p.hypothesis}, {"label", p.label}}
            .dump() +
        "\n";
  }
  write_file_atomic(dir / "pairs.data", jsonl);  // no telling extension: chosen by content
  write_pairs_tsv((dir / "pairs.tsv").string(), pairs);
  write_file_atomic(dir / "preds.jsonl", "{\"label\": \"N\"}\n{\"label\": \"E\"}\n");
  for (const char* data : {"pairs.data", "pairs.tsv"}) {
    auto r = run_cohex("eval --data " + q(dir / data) + " --predictions " + q(dir / "preds.jsonl") +
                       " --out " + q(dir / (std::string("ev-") + data)));
    ASSERT_EQ(r.exit_code, 0) << data << ": " << r.output;
    EXPECT_NE(r.output.find("all                    n =    2  accuracy 1.000"), std::string::npos)
        << r.output;
  }
  auto r = run_cohex("data stats --json " + q(dir / "pairs.data"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(parse_json(r.output, "stats").at("records").get<int>(), 2);
  r = run_cohex("rules --data " + q(dir / "pairs.data") + " --out " + q(dir / "rules.jsonl"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // train reads the same JSON Lines for its training and validation pairs.
  r = run_cohex("--quiet train --config " + q(inputs().train_config) +
                " --set data.train=" + q(dir / "pairs.data") +
                " --set data.val=" + q(dir / "pairs.data") + " --set output_dir=" + q(dir / "run"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_json_file((dir / "run" / "metrics.json").string()).at("best").at("val").at("n"),
            2);

  write_file_atomic(dir / "two.tsv", "premise\thypothesis\nP one\tH one\nP two\tH two\n");
  r = run_cohex("predict --model " + q(testing::fixtures_dir() / "deberta-v3-tiny") + " --data " +
                q(dir / "two.tsv") + " --out " + q(dir / "two-pred.jsonl"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string predictions = read_file(dir / "two-pred.jsonl");
  EXPECT_EQ(std::count(predictions.begin(), predictions.end(), '\n'), 2) << predictions;
  // --max-length 0 is "no truncation" in eval as in predict (one meaning per flag value).
  r = run_cohex("eval --data " + q(dir / "pairs.data") + " --model " +
                q(testing::fixtures_dir() / "deberta-v3-tiny") + " --max-length 0 --out " +
                q(dir / "ev-model"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = run_cohex("eval --data " + q(dir / "two.tsv") + " --predictions " + q(dir / "preds.jsonl") +
                " --out " + q(dir / "ev-two"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("a two-column premise/hypothesis file holds no labels"),
            std::string::npos)
      << r.output;
}

// `experiment --dry-run` resolves what the real run will read: a missing
// split folder and a typo in a system's `set` fail the dry run, naming the file and the key,
// and nothing is written.
TEST(ErrorsPointTheRightWay, DryRunChecksWhatTheRunWillRead) {
  const fs::path dir = testing::make_temp_dir("cli-contract-dry-run");
  const std::string recipe = (testing::source_dir() / "configs/train/paper.json").string();
  const auto config = [&](const std::string& name, const std::string& split, const char* set) {
    write_file_atomic(dir / name, Json{{"name", "dry"},
                                       {"data", {{"split_dir", split}}},
                                       {"systems",
                                        {{{"name", "BERT"},
                                          {"model", "bert-tiny"},
                                          {"mode", "fine-tune"},
                                          {"recipe", recipe},
                                          {"set", {set}}}}}}
                                      .dump());
    return "experiment " + q(dir / name) + " --dry-run --models-dir " + q(testing::fixtures_dir()) +
           " --out " + q(dir / "out");
  };
  auto r = run_cohex(config("missing.json", (dir / "no-such-split").string(), "train.epochs=1"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("data.split_dir: " + (dir / "no-such-split" / "train.csv").string() +
                          ": split file not found"),
            std::string::npos)
      << r.output;
  r = run_cohex(config("typo.json", "coexp:preprocessed", "train.epochz=1"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("recipe " + recipe), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("epochz"), std::string::npos) << r.output;
  r = run_cohex(config("fine.json", "coexp:preprocessed", "train.epochs=1"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// `recipe --dry-run` reads what the recipe will read (its stage configs with the recipe's
// coherence_set and finetune_set, the split, the --init folder) and writes nothing.
TEST(ErrorsPointTheRightWay, RecipeDryRunChecksWhatTheRunWillRead) {
  const fs::path dir = testing::make_temp_dir("cli-contract-recipe-dry-run");
  const fs::path offline = testing::source_dir() / "configs/offline";
  Json doc = read_json_file((offline / "recipe.json").string());
  // The recipe's relative paths are relative to its file: written beside it, absolute.
  doc["generate"]["config"] =
      (offline / "../ablations/generator-fidelity/seen-plus-new-authors-80.json").string();
  for (const char* key : {"architecture", "coherence", "finetune"}) {
    doc[key] = (offline / doc[key].get<std::string>()).string();
  }
  doc["output_dir"] = (dir / "out").string();
  doc["coherence_set"] = {"train.threadz=1"};
  write_file_atomic(dir / "typo.json", doc.dump());
  auto r = run_cohex("recipe " + q(dir / "typo.json") + " --dry-run");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("coherence_set"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("threadz"), std::string::npos) << r.output;
  doc["coherence_set"] = {"train.threads=1"};
  doc["finetune_set"] = {"train.epochz=20"};
  write_file_atomic(dir / "typo.json", doc.dump());
  r = run_cohex("recipe " + q(dir / "typo.json") + " --dry-run");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("epochz"), std::string::npos) << r.output;
  doc["finetune_set"] = {"train.epochs=20"};
  write_file_atomic(dir / "fine.json", doc.dump());
  r = run_cohex("recipe " + q(dir / "fine.json") + " --dry-run --init " + q(dir));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("not a model folder (no config.json"), std::string::npos) << r.output;
  r = run_cohex("recipe " + q(dir / "fine.json") + " --dry-run --split-dir " + q(dir));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("split file not found"), std::string::npos) << r.output;
  r = run_cohex("recipe " + q(dir / "fine.json") + " --dry-run");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("finetune+eval"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// configs/offline/recipe-nli.json names a corpus no machine of ours has: without it the error
// names the key and the file; with a file in MNLI's layout in its place the recipe resolves and
// plans the nli stage (it is never run here: docs/training.md, "An NLI corpus, where you have
// one").
TEST(ErrorsPointTheRightWay, TheNliRecipeNeedsOnlyItsCorpus) {
  const fs::path dir = testing::make_temp_dir("cli-contract-recipe-nli");
  const fs::path offline = testing::source_dir() / "configs/offline";
  Json doc = read_json_file((offline / "recipe-nli.json").string());
  ASSERT_EQ(doc["nli_corpora"].size(), 1u);
  EXPECT_EQ(doc["nli_corpora"][0], "../../data/nli/multinli_1.0_train.jsonl");
  doc["generate"]["config"] =
      (offline / "../ablations/generator-fidelity/seen-plus-new-authors-80.json").string();
  for (const char* key : {"architecture", "coherence", "finetune"}) {
    doc[key] = (offline / doc[key].get<std::string>()).string();
  }
  doc["output_dir"] = (dir / "out").string();
  doc["nli_corpora"] = {(dir / "multinli_1.0_train.jsonl").string()};
  write_file_atomic(dir / "nli.json", doc.dump());
  auto r = run_cohex("recipe " + q(dir / "nli.json") + " --dry-run");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("nli_corpora: file not found: " + (dir / "multinli").string()),
            std::string::npos)
      << r.output;
  write_file_atomic(dir / "multinli_1.0_train.jsonl",
                    "{\"gold_label\": \"neutral\", \"pairID\": \"1n\", \"sentence1\": \"A "
                    "cat sits.\", \"sentence2\": \"The cat is old.\"}\n");
  r = run_cohex("recipe " + q(dir / "nli.json") + " --dry-run");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("multinli_1.0_train.jsonl -> " + (dir / "out/nli").string()),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// Small inconsistencies that a command line shows: `quickstart --minutes 0` is
// refused by the flag's check (it printed a 300-digit range), and a model folder without
// config.json is named as an incomplete download, not as a checkpoint that is not there.
TEST(Consistency, SmallInconsistencies) {
  const fs::path dir = testing::make_temp_dir("cli-contract-small");
  auto r = run_cohex("quickstart --minutes 0 --out " + q(dir / "qs"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--minutes"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "qs"));
  fs::create_directories(dir / "models" / "half-downloaded");
  write_file_atomic(dir / "exp.json",
                    Json{{"name", "small"},
                         {"data", {{"split_dir", "coexp:preprocessed"}}},
                         {"systems",
                          {{{"name", "A"}, {"model", "half-downloaded"}, {"mode", "zero-shot"}},
                           {{"name", "B"}, {"model", "absent"}, {"mode", "zero-shot"}}}}}
                        .dump());
  r = run_cohex("experiment " + q(dir / "exp.json") + " --dry-run --models-dir " +
                q(dir / "models") + " --out " + q(dir / "out"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("half-downloaded/ has no config.json (not a complete Hugging Face model "
                          "folder)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("checkpoint not found: download the model into " +
                          (dir / "models" / "absent").string()),
            std::string::npos)
      << r.output;
  // One name for one thing: pairs in are --data and a file out is --out, as in eval and rules;
  // the old spellings still work, with a warning.
  write_file_atomic(dir / "two.tsv", "premise\thypothesis\nP\tH\n");
  const std::string model = q(testing::fixtures_dir() / "deberta-v3-tiny");
  r = run_cohex("predict --model " + model + " --input " + q(dir / "two.tsv") + " --output " +
                q(dir / "old.jsonl"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("cohex predict: warning: --input is deprecated; use --data"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--output is deprecated; use --out"), std::string::npos) << r.output;
  r = run_cohex("predict --model " + model + " --data " + q(dir / "two.tsv") + " --out " +
                q(dir / "new.jsonl"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("deprecated"), std::string::npos) << r.output;
  EXPECT_EQ(read_file(dir / "old.jsonl"), read_file(dir / "new.jsonl"));
  r = run_cohex("tokenize --model " + model);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cohex tokenize: --data is required"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace cohex
