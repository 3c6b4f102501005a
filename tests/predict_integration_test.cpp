// `cohex predict` and `cohex tokenize` end to end on each Hugging Face fixture folder: batch size
// 1 and 4 agree within 1e-5 and match the golden logits; JSONL and split-TSV input agree;
// `--quantize int8` stays close to float32; tokenize prints the golden tokens and ids.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/pair_record.h"
#include "tests/testing.h"

namespace cohex {
namespace {

namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

const char* const kModels[] = {"deberta-v3-tiny", "bert-tiny", "roberta-tiny"};

std::vector<Json> read_jsonl(const fs::path& path) {
  std::vector<Json> out;
  std::string text = read_file(path);
  size_t pos = 0;
  while (pos < text.size()) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    if (nl > pos) out.push_back(Json::parse(text.substr(pos, nl - pos)));
    pos = nl + 1;
  }
  return out;
}

// The golden cases as a JSONL input file (with an extra field predict must ignore).
fs::path write_inputs(const Json& golden, const fs::path& dir) {
  std::string jsonl;
  for (const auto& c : golden.at("cases")) {
    Json line = {{"premise", c.at("premise")}, {"hypothesis", c.at("hypothesis")}, {"id", 7}};
    jsonl += line.dump() + "\n";
  }
  fs::path path = dir / "pairs.jsonl";
  write_file_atomic(path, jsonl);
  return path;
}

std::vector<Json> run_predict(const fs::path& model,
                              const fs::path& input,
                              const fs::path& out,
                              int batch_size) {
  auto r = testing::run_cohex("-q predict --model " + testing::shell_quote(model.string()) +
                              " --data " + testing::shell_quote(input.string()) + " --out " +
                              testing::shell_quote(out.string()) + " --batch-size " +
                              std::to_string(batch_size));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  if (r.exit_code != 0) return {};
  return read_jsonl(out);
}

TEST(PredictIntegration, BatchSizesAgreeAndMatchGolden) {
  for (const char* name : kModels) {
    SCOPED_TRACE(name);
    const fs::path model = testing::fixtures_dir() / name;
    Json golden =
        read_json_file((testing::fixtures_dir() / (std::string(name) + ".golden.json")).string());
    Json config = read_json_file((model / "config.json").string());
    const auto& cases = golden.at("cases");
    const double atol = golden.at("atol").get<double>();
    auto tmp = testing::make_temp_dir("predict");
    fs::path input = write_inputs(golden, tmp);
    auto one = run_predict(model, input, tmp / "b1.jsonl", 1);
    auto four = run_predict(model, input, tmp / "b4.jsonl", 4);
    ASSERT_EQ(one.size(), cases.size());
    ASSERT_EQ(four.size(), cases.size());
    for (size_t i = 0; i < cases.size(); ++i) {
      auto l1 = one[i].at("logits").get<std::vector<double>>();
      auto l4 = four[i].at("logits").get<std::vector<double>>();
      auto want = cases[i].at("logits").get<std::vector<double>>();
      ASSERT_EQ(l1.size(), want.size()) << "case " << i;
      ASSERT_EQ(l4.size(), want.size()) << "case " << i;
      size_t best = 0;
      for (size_t k = 0; k < want.size(); ++k) {
        EXPECT_NEAR(l1[k], l4[k], 1e-5) << "case " << i << " logit " << k;
        EXPECT_NEAR(l1[k], want[k], atol) << "case " << i << " logit " << k;
        if (l1[k] > l1[best]) best = k;
      }
      std::string label = config.at("id2label").at(std::to_string(best)).get<std::string>();
      EXPECT_EQ(one[i].at("model_label"), label) << "case " << i;
      // The label and the probabilities' keys are coherence letters when the model's label
      // names map to them; bert-tiny's LABEL_k names do not, and keep their own.
      std::string key = label;
      if (std::string(name) != "bert-tiny") {
        std::string lower;
        for (char ch : label) lower += static_cast<char>(std::tolower(ch));
        key = lower == "entailment" ? "E" : lower == "neutral" ? "N" : "C";
      }
      EXPECT_EQ(one[i].at("label"), key) << "case " << i;
      const Json& probs = one[i].at("probs");
      ASSERT_TRUE(probs.is_object()) << probs.dump();
      ASSERT_EQ(probs.size(), want.size());
      double prob_sum = 0;
      for (const auto& [k, v] : probs.items()) {
        prob_sum += v.get<double>();
        EXPECT_LE(v.get<double>(), probs.at(key).get<double>()) << k;  // the label is argmax
      }
      EXPECT_NEAR(prob_sum, 1.0, 1e-5) << "case " << i;
    }
  }
}

TEST(PredictIntegration, Int8IsCloseToFloat32) {
  const fs::path model = testing::fixtures_dir() / "deberta-v3-tiny";
  const Json golden =
      read_json_file((testing::fixtures_dir() / "deberta-v3-tiny.golden.json").string());
  auto tmp = testing::make_temp_dir("predict-int8");
  const fs::path input = write_inputs(golden, tmp);
  const auto predict = [&](const std::string& quantize) {
    const fs::path out = tmp / (quantize + ".jsonl");
    auto r = run_cohex("-q predict --model " + shell_quote(model.string()) + " --data " +
                       shell_quote(input.string()) + " --batch-size 4 --quantize " + quantize +
                       " --out " + shell_quote(out.string()));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return r.exit_code == 0 ? read_jsonl(out) : std::vector<Json>{};
  };
  const std::vector<Json> fp32 = predict("none"), int8 = predict("int8");
  ASSERT_EQ(fp32.size(), golden.at("cases").size());
  ASSERT_EQ(int8.size(), fp32.size());
  double worst = 0;
  for (size_t i = 0; i < fp32.size(); ++i) {
    const auto a = fp32[i].at("logits").get<std::vector<double>>();
    const auto b = int8[i].at("logits").get<std::vector<double>>();
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
    // deberta-v3-tiny's top two logits are at least 0.11 apart in every case.
    EXPECT_EQ(fp32[i].at("label"), int8[i].at("label")) << "pair " << i;
    // --quantize none is the float32 model: the golden logits.
    const auto want = golden.at("cases")[i].at("logits").get<std::vector<double>>();
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_NEAR(a[k], want[k], golden.at("atol").get<double>());
    }
  }
  EXPECT_GT(worst, 1e-6);  // int8 really ran
  EXPECT_LE(worst, 0.05);  // model/quantize_golden_test.cpp's tolerance
}

TEST(PredictIntegration, SplitTsvInputGivesTheSameLogits) {
  const fs::path model = testing::fixtures_dir() / "roberta-tiny";
  Json golden = read_json_file((testing::fixtures_dir() / "roberta-tiny.golden.json").string());
  auto tmp = testing::make_temp_dir("predict-tsv");
  std::vector<PairRecord> records;
  for (const auto& c : golden.at("cases")) {
    PairRecord r;
    r.task_id = "t";
    r.task_type = "boil water";
    r.premise_type = "plan";
    r.premise = c.at("premise").get<std::string>();
    r.hypothesis = c.at("hypothesis").get<std::string>();
    r.label = "E";
    records.push_back(r);
  }
  write_pairs_tsv((tmp / "test.csv").string(), records);
  auto from_tsv = run_predict(model, tmp / "test.csv", tmp / "tsv.jsonl", 3);
  auto from_jsonl = run_predict(model, write_inputs(golden, tmp), tmp / "jsonl.jsonl", 3);
  ASSERT_EQ(from_tsv.size(), golden.at("cases").size());
  ASSERT_EQ(from_jsonl.size(), from_tsv.size());
  for (size_t i = 0; i < from_tsv.size(); ++i) {
    EXPECT_EQ(from_tsv[i].at("logits"), from_jsonl[i].at("logits")) << "case " << i;
    // The TSV's row identity travels into the predictions, for eval to check the alignment.
    EXPECT_EQ(from_tsv[i].at("task_id"), "t");
    EXPECT_EQ(from_tsv[i].at("premise_type"), "plan");
    EXPECT_FALSE(from_jsonl[i].contains("task_id"));
  }
}

// `cohex predict`'s output is accepted by `cohex eval --predictions` as it is,
// and scores exactly what `cohex eval --model` scores on the same split.
TEST(OnePairsAndPredictionsFormat, PredictOutputIsEvalInput) {
  const fs::path model = testing::fixtures_dir() / "deberta-v3-tiny";
  const fs::path tmp = testing::make_temp_dir("predict-eval");
  std::vector<PairRecord> test =
      read_pairs_tsv((testing::coexp_dir() / "preprocessed/test.csv").string());
  test.resize(40);
  const fs::path data = tmp / "test.csv";
  write_pairs_tsv(data.string(), test);
  auto r = run_cohex("-q predict --model " + shell_quote(model.string()) + " --data " +
                     shell_quote(data.string()) + " --max-length 128 --batch-size 8 --out " +
                     shell_quote((tmp / "pred.jsonl").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_cohex("-q eval --data " + shell_quote(data.string()) + " --predictions " +
                shell_quote((tmp / "pred.jsonl").string()) + " --out " +
                shell_quote((tmp / "from-predict").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_cohex("-q eval --data " + shell_quote(data.string()) + " --model " +
                shell_quote(model.string()) + " --max-length 128 --batch-size 8 --out " +
                shell_quote((tmp / "from-model").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Json a = read_json_file((tmp / "from-predict/report.json").string());
  const Json b = read_json_file((tmp / "from-model/report.json").string());
  EXPECT_EQ(a.at("subsets"), b.at("subsets"));
  // Eval's own predictions.jsonl has the same shape: label and probs keyed by C/E/N.
  const std::string first = read_file(tmp / "from-model/predictions.jsonl");
  const Json line = Json::parse(first.substr(0, first.find('\n')));
  EXPECT_TRUE(line.at("probs").is_object());
  EXPECT_TRUE(line.at("probs").contains("E"));
}

TEST(PredictIntegration, TokenizePrintsGoldenIds) {
  for (const char* name : kModels) {
    SCOPED_TRACE(name);
    const fs::path model = testing::fixtures_dir() / name;
    Json golden =
        read_json_file((testing::fixtures_dir() / (std::string(name) + ".golden.json")).string());
    auto tmp = testing::make_temp_dir("tokenize");
    fs::path input = write_inputs(golden, tmp);
    auto r = testing::run_cohex("tokenize --model " + testing::shell_quote(model.string()) +
                                " --data " + testing::shell_quote(input.string()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    write_file_atomic(tmp / "out.jsonl", r.output);
    auto lines = read_jsonl(tmp / "out.jsonl");
    const auto& cases = golden.at("cases");
    ASSERT_EQ(lines.size(), cases.size());
    for (size_t i = 0; i < cases.size(); ++i) {
      EXPECT_EQ(lines[i].at("tokens"), cases[i].at("tokens")) << "case " << i;
      EXPECT_EQ(lines[i].at("input_ids"), cases[i].at("input_ids")) << "case " << i;
      if (!cases[i].at("token_type_ids").is_null()) {
        EXPECT_EQ(lines[i].at("token_type_ids"), cases[i].at("token_type_ids")) << "case " << i;
      }
    }
  }
}

TEST(PredictIntegration, BadInputIsExitStatus2) {
  const fs::path model = testing::fixtures_dir() / "bert-tiny";
  auto tmp = testing::make_temp_dir("predict-bad");
  write_file_atomic(tmp / "bad.jsonl", "{\"premise\": \"a\"}\n");
  auto r = testing::run_cohex("-q predict --model " + testing::shell_quote(model.string()) +
                              " --data " + testing::shell_quote((tmp / "bad.jsonl").string()) +
                              " --out " + testing::shell_quote((tmp / "out.jsonl").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("line 1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("hypothesis"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp / "out.jsonl"));
}

}  // namespace
}  // namespace cohex
