// `cohex eval --predictions` end to end on the authors' test split: every subset of the
// paper's Tables I–IV with the sizes the paper's test set has, numbers equal to
// eval/metrics on the same labels, charts that parse, and errors that name the line.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/pair_record.h"
#include "eval/metrics.h"
#include "eval/report.h"
#include "eval/run_eval.h"
#include "tests/testing.h"
#include "tests/xml_check.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

std::string test_csv() { return (testing::coexp_dir() / "preprocessed/test.csv").string(); }

// The gold label, except every 7th row shifted to the next class and every 11th predicted N: a
// deterministic pattern of errors in every class.
std::vector<Coherence> predicted_for(const std::vector<PairRecord>& data) {
  std::vector<Coherence> out;
  for (size_t i = 0; i < data.size(); ++i) {
    Coherence c = *parse_coherence(data[i].label);
    if (i % 7 == 3) c = static_cast<Coherence>((static_cast<int>(c) + 1) % kNumCoherence);
    if (i % 11 == 5) c = Coherence::kN;
    out.push_back(c);
  }
  return out;
}

std::string predictions_text(const std::vector<PairRecord>& data,
                             const std::vector<Coherence>& labels) {
  std::string text;
  for (size_t i = 0; i < data.size(); ++i) {
    Json line = {{"label", to_string(labels[i])}};
    if (i % 2 == 0) line["task_id"] = data[i].task_id;
    if (i % 3 == 0) line["premise_type"] = data[i].premise_type;
    text += line.dump() + "\n";
  }
  return text;
}

TEST(EvalIntegration, PredictionsFileOnTestSplit) {
  std::vector<PairRecord> data = read_pairs_tsv(test_csv());
  ASSERT_EQ(data.size(), 364u);
  std::vector<Coherence> predicted = predicted_for(data);
  fs::path tmp = testing::make_temp_dir("eval-it");
  fs::path preds = tmp / "preds.jsonl";
  write_file_atomic(preds, predictions_text(data, predicted));
  fs::path out = tmp / "report";

  const std::string train_csv = (fs::path(test_csv()).parent_path() / "train.csv").string();
  // Named as in train and experiment configs: coexp:REL is REL inside the authors' data.
  ::setenv("COHEX_COEXP_DIR", fs::path(test_csv()).parent_path().parent_path().c_str(), 1);
  auto r = run_cohex("eval --data coexp:preprocessed/test.csv --predictions " +
                     shell_quote(preds.string()) + " --out " + shell_quote(out.string()) +
                     " --name Ours --train coexp:preprocessed/train.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  Json report = read_json_file((out / "report.json").string());
  const Json& subsets = report.at("subsets");
  // Five paper subsets, novel, two sources, ten families.
  EXPECT_EQ(subsets.size(), 18u);
  // Measured on the authors' split: 91 of the 364 test pairs also occur in train.csv; 253
  // CounterFactual and 111 RoboFail pairs.
  EXPECT_EQ(subsets.at("novel").at("n"), 364 - 91);
  EXPECT_EQ(subsets.at("source:counterfactual").at("n"), 253);
  EXPECT_EQ(subsets.at("source:robofail").at("n"), 111);
  EXPECT_EQ(subsets.at("family:action-failed_c").at("n"), 41);
  EXPECT_EQ(subsets.at("family:missing_c").at("n"), 16);
  long long family_total = 0;
  for (const auto& item : subsets.items()) {
    if (item.key().rfind("family:", 0) == 0) family_total += item.value().at("n").get<long long>();
  }
  EXPECT_EQ(family_total, 253);
  EXPECT_EQ(subsets.at("all").at("n"), 364);
  EXPECT_EQ(subsets.at("plan").at("n"), 180);
  EXPECT_EQ(subsets.at("observation").at("n"), 184);
  EXPECT_EQ(subsets.at("unseen").at("n"), 80);
  EXPECT_GT(subsets.at("triplet").at("n").get<int>(), 0);

  // The file's numbers are eval/metrics' numbers on the same labels, for every subset.
  eval::EvalOptions with_train;
  with_train.training_pairs = eval::pair_keys(read_pairs_tsv(train_csv));
  eval::EvalResult expected = eval::evaluate(data, predicted, with_train);
  eval::EvalResult got = eval::parse_report_json(report, "report.json");
  ASSERT_EQ(got.subset_names(), expected.subset_names());
  for (const std::string& name : expected.subset_names()) {
    SCOPED_TRACE(name);
    const eval::Metrics& e = expected.subset(name);
    const eval::Metrics& g = got.subset(name);
    EXPECT_EQ(g.n, e.n);
    EXPECT_DOUBLE_EQ(g.accuracy, e.accuracy);
    EXPECT_DOUBLE_EQ(g.macro_f1, e.macro_f1);
    EXPECT_DOUBLE_EQ(g.weighted_f1, e.weighted_f1);
    EXPECT_EQ(g.confusion, e.confusion);
    for (int c = 0; c < kNumCoherence; ++c) {
      EXPECT_DOUBLE_EQ(g.per_class[c].precision, e.per_class[c].precision);
      EXPECT_DOUBLE_EQ(g.per_class[c].recall, e.per_class[c].recall);
      EXPECT_DOUBLE_EQ(g.per_class[c].f1, e.per_class[c].f1);
      EXPECT_EQ(g.per_class[c].support, e.per_class[c].support);
    }
  }
  // The gold class counts of the paper's test set, independent of the predictions.
  EXPECT_EQ(got.subset("all").of(Coherence::kC).support, 85);
  EXPECT_EQ(got.subset("all").of(Coherence::kE).support, 115);
  EXPECT_EQ(got.subset("all").of(Coherence::kN).support, 164);
  // Not a perfect score, not a broken one.
  EXPECT_LT(got.subset("all").accuracy, 1.0);
  EXPECT_GT(got.subset("all").accuracy, 0.7);

  std::string md = read_file(out / "report.md");
  for (const char* s :
       {"Table I", "Table IV", "| Ours (paper) | 0.87 | 0.85 | 0.91 | 0.87 |",
        "Δ this run − paper Ours", "| novel | 273 |", "| source:counterfactual | 253 |"}) {
    EXPECT_NE(md.find(s), std::string::npos) << s;
  }
  for (const char* svg : {"confusion.svg", "f1.svg"}) {
    std::string root;
    EXPECT_EQ(testing::xml_well_formedness_error(read_file(out / svg), &root), "") << svg;
    EXPECT_EQ(root, "svg") << svg;
  }
  Json info = read_json_file((out / "run_info.json").string());
  EXPECT_EQ(info.at("config").at("predictions"), preds.string());
  EXPECT_NE(info.at("command").get<std::string>().find("cohex eval"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "predictions.jsonl"));  // no model was run

  EXPECT_EQ(info.at("config").at("train"), Json::array({train_csv}));

  // A second run replaces the report folder; without --train there is no `novel`.
  auto again = run_cohex("eval --data " + shell_quote(test_csv()) + " --predictions " +
                         shell_quote(preds.string()) + " --out " + shell_quote(out.string()));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_FALSE(read_json_file((out / "report.json").string()).at("subsets").contains("novel"));

  // A training file that does not exist is a user error, and the report is left as it was.
  auto missing = run_cohex("eval --data " + shell_quote(test_csv()) + " --predictions " +
                           shell_quote(preds.string()) + " --out " + shell_quote(out.string()) +
                           " --train " + shell_quote((tmp / "nope.csv").string()));
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("nope.csv"), std::string::npos) << missing.output;
}

// `novel` without --train: the training file a run recorded in run_info.json (the model folder's
// own, or its parent's for a run's best/), and nothing when the recorded file is gone.
TEST(EvalIntegration, RecordedTrainingFileDefinesNovel) {
  fs::path tmp = testing::make_temp_dir("eval-it-recorded");
  fs::create_directories(tmp / "run" / "best");
  write_file_atomic(tmp / "train.tsv", "x");
  write_file_atomic(tmp / "run" / "run_info.json",
                    Json({{"command", "cohex train"},
                          {"config", {{"data", {{"train", (tmp / "train.tsv").string()}}}}}})
                        .dump());
  EXPECT_EQ(eval::recorded_training_file((tmp / "run" / "best").string()),
            (tmp / "train.tsv").string());
  EXPECT_EQ(eval::recorded_training_file((tmp / "run").string()), (tmp / "train.tsv").string());
  fs::remove(tmp / "train.tsv");
  EXPECT_EQ(eval::recorded_training_file((tmp / "run" / "best").string()), "");
  EXPECT_EQ(eval::recorded_training_file(tmp.string()), "");
}

TEST(EvalIntegration, BadPredictionsAreUserErrorsNamingTheLine) {
  std::vector<PairRecord> data = read_pairs_tsv(test_csv());
  std::vector<Coherence> predicted = predicted_for(data);
  fs::path tmp = testing::make_temp_dir("eval-it-bad");
  fs::path out = tmp / "report";
  auto eval_with = [&](const std::string& text) {
    fs::path preds = tmp / "bad.jsonl";
    write_file_atomic(preds, text);
    return run_cohex("eval --data " + shell_quote(test_csv()) + " --predictions " +
                     shell_quote(preds.string()) + " --out " + shell_quote(out.string()));
  };

  // Line 10 names the task_id of row 11.
  std::string text;
  for (size_t i = 0; i < data.size(); ++i) {
    Json line = {{"label", to_string(predicted[i])}, {"task_id", data[i == 9 ? 10 : i].task_id}};
    text += line.dump() + "\n";
  }
  ASSERT_NE(data[9].task_id, data[10].task_id);
  auto r = eval_with(text);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.jsonl: line 10: task_id"), std::string::npos) << r.output;

  // One line short.
  std::string shorter = predictions_text(data, predicted);
  shorter.erase(shorter.rfind('\n', shorter.size() - 2) + 1);
  r = eval_with(shorter);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("line 364: missing"), std::string::npos) << r.output;

  // One line too many.
  r = eval_with(predictions_text(data, predicted) + "{\"label\": \"E\"}\n");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("line 365: extra prediction"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "no report may be left after an error";

  // --model and --predictions together, and neither.
  r = run_cohex("eval --data " + shell_quote(test_csv()) + " --predictions x --model y --out " +
                shell_quote(out.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = run_cohex("eval --data " + shell_quote(test_csv()) + " --out " + shell_quote(out.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;

  // An --out folder that is not a previous report is never replaced.
  fs::create_directories(tmp / "precious");
  write_file_atomic(tmp / "precious/model.safetensors", "weights");
  write_file_atomic(tmp / "ok.jsonl", predictions_text(data, predicted));
  r = run_cohex("eval --data " + shell_quote(test_csv()) + " --predictions " +
                shell_quote((tmp / "ok.jsonl").string()) + " --out " +
                shell_quote((tmp / "precious").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(fs::exists(tmp / "precious/model.safetensors"));
}

TEST(EvalIntegration, ModelRunWritesPredictionsThatScoreTheSame) {
  // A tiny MNLI-style checkpoint (labels entailment/neutral/contradiction) stands in for the
  // zero-shot baselines: its own head, labels mapped by name.
  fs::path model = testing::fixtures_dir() / "deberta-v3-tiny";
  fs::path tmp = testing::make_temp_dir("eval-it-model");
  fs::path out = tmp / "report";
  auto r = run_cohex("-q eval --data " + shell_quote(test_csv()) + " --model " +
                     shell_quote(model.string()) + " --out " + shell_quote(out.string()) +
                     " --max-length 128 --batch-size 16");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::vector<PairRecord> data = read_pairs_tsv(test_csv());
  std::string preds = read_file(out / "predictions.jsonl");
  EXPECT_EQ(std::count(preds.begin(), preds.end(), '\n'), 364);
  Json first = Json::parse(preds.substr(0, preds.find('\n')));
  EXPECT_EQ(first.at("task_id"), data[0].task_id);
  double total = 0;
  for (const char* c : {"C", "E", "N"}) total += first.at("probs").at(c).get<double>();
  EXPECT_NEAR(total, 1.0, 1e-5);
  Json info = read_json_file((out / "run_info.json").string());
  EXPECT_EQ(info.at("config").at("name"), "deberta-v3-tiny");

  // Scoring the written predictions file gives the same report.
  fs::path again = tmp / "again";
  r = run_cohex("eval --data " + shell_quote(test_csv()) + " --predictions " +
                shell_quote((out / "predictions.jsonl").string()) + " --out " +
                shell_quote(again.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_json_file((again / "report.json").string()),
            read_json_file((out / "report.json").string()));

  // A head whose labels have no coherence names (LABEL_0...) is refused, naming the label.
  r = run_cohex("-q eval --data " + shell_quote(test_csv()) + " --model " +
                shell_quote((testing::fixtures_dir() / "bert-tiny").string()) + " --out " +
                shell_quote((tmp / "bert").string()) + " --max-length 128");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("LABEL_0"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp / "bert"));
}

}  // namespace
}  // namespace cohex
