// A split's held-out task types travel with it. A split made with other unseen task
// types is scored on exactly those by `cohex eval` (no flags) and `cohex experiment`; the
// authors' files keep the paper's three wherever they are copied; a training file that holds a
// Table IV task type is refused unless --allow-seen-unseen.

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/pair_record.h"
#include "tests/testing.h"
#include "train/test_fixtures.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::count_of;
using testing::run_cohex;
using testing::shell_quote;

const std::set<std::string> kHeldOut = {"water plant", "cook egg", "switch devices"};

// One split for every test of this file: `cohex split --seed 7` with three other task types.
const fs::path& split7() {
  static const fs::path dir = [] {
    const fs::path out = testing::make_temp_dir("unseen-split7") / "split7";
    const fs::path coexp = testing::coexp_dir();
    auto r =
        run_cohex("split --rf " + shell_quote((coexp / "RoboFail_generated_w_SRL.json").string()) +
                  " --cf " + shell_quote((coexp / "CounterFactual_generated.json").string()) +
                  " --seed 7 --unseen-task-types 'water plant,cook egg,switch devices' --out " +
                  shell_quote(out.string()));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return out;
  }();
  return dir;
}

int pairs_of(const fs::path& tsv, const std::set<std::string>& types) {
  int n = 0;
  for (const PairRecord& p : read_pairs_tsv(tsv.string())) n += types.count(p.task_type);
  return n;
}

// Every row predicted N: the subsets' sizes are what is checked, not the scores.
fs::path all_n_predictions(const fs::path& tsv, const fs::path& dir) {
  std::string text;
  for (size_t i = 0; i < read_pairs_tsv(tsv.string()).size(); ++i) text += "{\"label\": \"N\"}\n";
  write_file_atomic(dir / "preds.jsonl", text);
  return dir / "preds.jsonl";
}

long long unseen_n(const fs::path& report_dir) {
  const Json report = read_json_file((report_dir / "report.json").string());
  return report.at("subsets").at("unseen").at("n").get<long long>();
}

TEST(UnseenSplitIntegration, EvalReadsTheSplitsOwnHeldOutTaskTypes) {
  const fs::path test = split7() / "test.csv";
  const int expected = pairs_of(test, kHeldOut);
  ASSERT_GT(expected, 0);
  EXPECT_EQ(pairs_of(split7() / "train.csv", kHeldOut), 0);
  const fs::path tmp = testing::make_temp_dir("unseen-eval");
  const fs::path preds = all_n_predictions(test, tmp);
  auto r = run_cohex("eval --data " + shell_quote(test.string()) + " --predictions " +
                     shell_quote(preds.string()) + " --out " + shell_quote((tmp / "ev").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(unseen_n(tmp / "ev"), expected);
  const std::string md = read_file((tmp / "ev" / "report.md").string());
  EXPECT_NE(md.find("Table IV: task types unseen in training (water plant, cook egg, switch "
                    "devices), from " +
                    (split7() / "run_info.json").string()),
            std::string::npos)
      << md;
  // Not the paper's test split: no paper rows at all, and one line says why.
  EXPECT_NE(md.find("Paper rows not shown: this test set is not the paper's split ("),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("(paper)"), std::string::npos) << md;
  // An explicit list that contradicts the split's record is refused before anything is written.
  r = run_cohex("eval --data " + shell_quote(test.string()) + " --predictions " +
                shell_quote(preds.string()) + " --unseen-task-types 'make salad' --out " +
                shell_quote((tmp / "ev2").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("disagrees with the split"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp / "ev2"));
}

TEST(UnseenSplitIntegration, AuthorsFilesKeepThePapersThreeWhereverCopied) {
  const fs::path tmp = testing::make_temp_dir("unseen-authors");
  fs::copy_file(testing::coexp_dir() / "preprocessed" / "test.csv", tmp / "test.csv");
  const fs::path preds = all_n_predictions(tmp / "test.csv", tmp);
  auto r = run_cohex("eval --data " + shell_quote((tmp / "test.csv").string()) + " --predictions " +
                     shell_quote(preds.string()) + " --out " + shell_quote((tmp / "ev").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(unseen_n(tmp / "ev"), 80);
  EXPECT_NE(read_file((tmp / "ev" / "report.md").string())
                .find("task types unseen in training (make salad, warm water, store egg)"),
            std::string::npos);
  // Trained on split7's train.csv, which holds make salad: Table IV would be a seen-task score.
  const std::string args = "eval --data " + shell_quote((tmp / "test.csv").string()) +
                           " --predictions " + shell_quote(preds.string()) + " --train " +
                           shell_quote((split7() / "train.csv").string()) + " --out ";
  r = run_cohex(args + shell_quote((tmp / "ev2").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find((split7() / "train.csv").string() + ": the training data holds"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("of \"make salad\""), std::string::npos) << r.output;
  r = run_cohex(args + shell_quote((tmp / "ev3").string()) + " --allow-seen-unseen");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST(UnseenSplitIntegration, ExperimentReportsTableIVOnTheSplitsTaskTypes) {
  const fs::path tmp = testing::make_temp_dir("unseen-experiment");
  const fs::path config = tmp / "exp.json";
  write_file_atomic(config, Json{{"name", "split7-rules"},
                                 {"data", {{"split_dir", split7().string()}}},
                                 {"bootstrap_samples", 0},
                                 {"systems", {{{"name", "Rules"}, {"mode", "rules"}}}}}
                                .dump());
  auto r = run_cohex("experiment " + shell_quote(config.string()) + " --out " +
                     shell_quote((tmp / "out").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Json results = read_json_file((tmp / "out" / "results.json").string());
  EXPECT_EQ(results.at("systems").at(0).at("subsets").at("unseen").at("n").get<int>(),
            pairs_of(split7() / "test.csv", kHeldOut));
  EXPECT_EQ(results.at("unseen_task_types").at("types"),
            Json({"water plant", "cook egg", "switch devices"}));
  const std::string md = read_file((tmp / "out" / "results.md").string());
  EXPECT_NE(md.find("## Table IV — task types unseen in training (water plant, cook egg, switch "
                    "devices)"),
            std::string::npos)
      << md;
  // Not the paper's test split: none of the paper's rows, and one line says why.
  EXPECT_EQ(count_of(md, "| paper |"), 0) << md;
  EXPECT_EQ(count_of(md, "Paper rows not shown: this test set is not the paper's split ("), 1)
      << md;
}

// The paper's published rows stand beside cohex's in results.md and in eval's report.md and
// f1.svg only when the test set is the paper's split (the authors' test.csv, wherever it was
// copied); beside another test set one line says why. A subset without pairs is one sentence.
TEST(TrustAtTheSeams, ResultsAndEvalReportsCompareLikeWithLike) {
  const fs::path tmp = testing::make_temp_dir("paper-rows");
  const std::string kAbsent = "Paper rows not shown: this test set is not the paper's split (";
  auto experiment = [&](const fs::path& split_dir, const std::string& name) {
    const fs::path config = tmp / (name + ".json");
    write_file_atomic(config, Json{{"name", name},
                                   {"data", {{"split_dir", split_dir.string()}}},
                                   {"bootstrap_samples", 0},
                                   {"systems", {{{"name", "Rules"}, {"mode", "rules"}}}}}
                                  .dump());
    auto r = run_cohex("experiment " + shell_quote(config.string()) + " --out " +
                       shell_quote((tmp / name).string()));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return read_file((tmp / name / "results.md").string());
  };
  auto eval = [&](const fs::path& test, const std::string& name) {
    const fs::path dir = tmp / name;
    fs::create_directories(dir);
    auto r = run_cohex("eval --data " + shell_quote(test.string()) + " --predictions " +
                       shell_quote(all_n_predictions(test, dir).string()) + " --name Ours --out " +
                       shell_quote((dir / "ev").string()));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return std::pair{read_file((dir / "ev" / "report.md").string()),
                     read_file((dir / "ev" / "f1.svg").string())};
  };
  const fs::path paper = tmp / "paper-split";
  fs::copy(testing::coexp_dir() / "preprocessed", paper);
  {
    SCOPED_TRACE("the paper's split, copied");
    const std::string md = experiment(paper, "paper-exp");
    EXPECT_EQ(count_of(md, "| Ours | paper |"), 4) << md;  // Tables I-IV
    EXPECT_EQ(count_of(md, "| paper |"), 5 + 3 + 3 + 3) << md;
    EXPECT_EQ(md.find("Paper rows not shown"), std::string::npos) << md;
    const auto [report, f1] = eval(paper / "test.csv", "paper-eval");
    EXPECT_EQ(count_of(report, "| Ours (paper) |"), 4) << report;
    EXPECT_NE(report.find("Δ this run − paper Ours"), std::string::npos) << report;
    EXPECT_EQ(report.find("Paper rows not shown"), std::string::npos) << report;
    EXPECT_NE(f1.find("paper: Ours"), std::string::npos) << f1;
    EXPECT_EQ(f1.find("paper rows not shown"), std::string::npos) << f1;
  }
  const fs::path test7 = split7() / "test.csv";
  const size_t n7 = read_pairs_tsv(test7.string()).size();
  {
    SCOPED_TRACE("another split");
    const std::string md = experiment(split7(), "split7-exp");
    EXPECT_EQ(count_of(md, "| paper |"), 0) << md;
    EXPECT_NE(md.find(kAbsent + test7.string() + ", n = " + std::to_string(n7) + ")."),
              std::string::npos)
        << md;
    const auto [report, f1] = eval(test7, "split7-eval");
    EXPECT_EQ(count_of(report, "(paper)"), 0) << report;
    EXPECT_EQ(report.find("Δ this run"), std::string::npos) << report;
    EXPECT_EQ(count_of(report, kAbsent + test7.string() + ", n = " + std::to_string(n7) + ")."), 1)
        << report;
    EXPECT_EQ(f1.find("paper: "), std::string::npos) << f1;
    // (the SVG writes the apostrophe as an entity)
    EXPECT_NE(f1.find("paper rows not shown: this test set is not the paper"), std::string::npos)
        << f1;
  }
  {
    SCOPED_TRACE("a test set without RoboFail pairs");
    const fs::path dir = tmp / "counterfactual-only";
    fs::copy(split7(), dir);
    std::vector<PairRecord> pairs;
    for (const PairRecord& p : read_pairs_tsv(test7.string())) {
      if (p.task_id.find("autogen") != std::string::npos) pairs.push_back(p);
    }
    ASSERT_FALSE(pairs.empty());
    ASSERT_LT(pairs.size(), n7);
    write_pairs_tsv((dir / "test.csv").string(), pairs);
    const std::string md = experiment(dir, "cf-exp");
    EXPECT_NE(md.find("No RoboFail pairs in this test set."), std::string::npos) << md;
    EXPECT_EQ(md.find("## `source:robofail` (n = 0)\n\n|"), std::string::npos) << md;
    const auto [report, f1] = eval(dir / "test.csv", "cf-eval");
    EXPECT_NE(report.find("No RoboFail pairs in this test set."), std::string::npos) << report;
    EXPECT_EQ(report.find("| source:robofail | 0 | –"), std::string::npos) << report;
  }
}

TEST(UnseenSplitIntegration, ExperimentNamingATrainingTaskAsUnseenIsRefused) {
  const fs::path tmp = testing::make_temp_dir("unseen-refused");
  const fs::path config = tmp / "exp.json";
  write_file_atomic(
      config,
      Json{{"name", "seen-as-unseen"},
           {"data", {{"split_dir", "coexp:preprocessed"}, {"unseen_task_types", {"boil water"}}}},
           {"systems", {{{"name", "Rules"}, {"mode", "rules"}}}}}
          .dump());
  auto r = run_cohex("experiment " + shell_quote(config.string()) + " --dry-run --out " +
                     shell_quote((tmp / "out").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("train.csv: the training data holds"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("of \"boil water\""), std::string::npos) << r.output;
  r = run_cohex("experiment " + shell_quote(config.string()) +
                " --dry-run --allow-seen-unseen --out " + shell_quote((tmp / "out").string()));
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

// `cohex train`'s test scoring reports Table IV on the test folder's recorded task types, and
// refuses training data that holds one of them.
TEST(UnseenSplitIntegration, TrainScoresTheTestFoldersUnseenSubset) {
  const fs::path tmp = testing::make_temp_dir("unseen-train");
  std::vector<PairRecord> pairs = train::test::golden_training_pairs(train::test::golden_deberta());
  write_pairs_tsv((tmp / "train.tsv").string(), pairs);  // all "boil water"
  write_pairs_tsv((tmp / "val.tsv").string(), {pairs.begin(), pairs.begin() + 4});
  std::vector<PairRecord> test(pairs.begin(), pairs.begin() + 6);
  for (size_t i = 0; i < 4; ++i) test[i].task_type = "cook egg";
  const auto test_folder = [&](const std::string& name, const std::string& held_out) {
    fs::create_directories(tmp / name);
    write_pairs_tsv((tmp / name / "test.csv").string(), test);
    write_file_atomic(tmp / name / "run_info.json",
                      Json{{"config", {{"unseen_task_types", {held_out}}}}}.dump());
    return tmp / name / "test.csv";
  };
  Json doc = train::test::tiny_config(tmp / "train.tsv", tmp / "val.tsv", tmp / "run");
  doc["data"]["test"] = test_folder("split", "cook egg").string();
  doc["train"] = {{"epochs", 1}, {"batch_size", 8}, {"threads", 1}};
  write_file_atomic(tmp / "train.json", doc.dump());
  auto r = run_cohex("--quiet train --config " + shell_quote((tmp / "train.json").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Json unseen =
      read_json_file((tmp / "run" / "metrics.json").string()).at("best").at("test").at("unseen");
  EXPECT_EQ(unseen.at("n").get<int>(), 4);
  EXPECT_EQ(unseen.at("task_types"), Json({"cook egg"}));
  EXPECT_EQ(unseen.at("from").get<std::string>(), (tmp / "split" / "run_info.json").string());
  // A split that holds out the training data's own task type is refused before training.
  doc["data"]["test"] = test_folder("seen", "boil water").string();
  doc["output_dir"] = (tmp / "run2").string();
  write_file_atomic(tmp / "train2.json", doc.dump());
  r = run_cohex("--quiet train --config " + shell_quote((tmp / "train2.json").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("of \"boil water\""), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp / "run2" / "metrics.json"));
}

}  // namespace
}  // namespace cohex
