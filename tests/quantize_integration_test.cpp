// `--quantize` on the command line: eval --model and bench run int8; a bad value, eval without
// --model, the commands that train, and bench's training step or bf16 are refused with exit 2 and
// a message saying why. (Its effect on predict's logits: tests/predict_integration_test.cpp; on
// the models: model/quantize_golden_test.cpp.)

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "tests/testing.h"

namespace cohex {
namespace {

namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

// `cohex <args>` exits 2 saying `message`.
void expect_refused(const std::string& args, const std::string& message) {
  const auto r = run_cohex(args);
  EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
  EXPECT_NE(r.output.find(message), std::string::npos) << args << ": " << r.output;
}

// The "probs" of every line of a predictions.jsonl, in C, E, N order.
std::vector<std::vector<double>> probs_of(const fs::path& predictions) {
  std::vector<std::vector<double>> out;
  const std::string text = read_file(predictions);
  for (size_t pos = 0, nl; pos < text.size(); pos = nl + 1) {
    nl = std::min(text.find('\n', pos), text.size());
    if (nl == pos) continue;
    const Json p = Json::parse(text.substr(pos, nl - pos)).at("probs");
    out.push_back({p.at("C").get<double>(), p.at("E").get<double>(), p.at("N").get<double>()});
  }
  return out;
}

TEST(QuantizeCli, EvalRunsTheModelInInt8) {
  const fs::path dir = testing::make_temp_dir("quantize-eval");
  const std::string model = shell_quote((testing::fixtures_dir() / "deberta-v3-tiny").string());
  for (const std::string q : {"none", "int8"}) {
    const auto r = run_cohex("-q eval --data coexp:preprocessed/test.csv --model " + model +
                             " --quantize " + q + " --out " + shell_quote((dir / q).string()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const auto fp32 = probs_of(dir / "none" / "predictions.jsonl");
  const auto int8 = probs_of(dir / "int8" / "predictions.jsonl");
  ASSERT_EQ(fp32.size(), 364u);
  ASSERT_EQ(int8.size(), fp32.size());
  double worst = 0;
  size_t clear = 0;
  for (size_t i = 0; i < fp32.size(); ++i) {
    for (size_t k = 0; k < 3; ++k) worst = std::max(worst, std::abs(fp32[i][k] - int8[i][k]));
    // Where float32 decides by more than 0.1 of probability, int8 decides alike.
    std::vector<double> sorted = fp32[i];
    std::sort(sorted.begin(), sorted.end());
    if (sorted[2] - sorted[1] <= 0.1) continue;
    ++clear;
    const auto top = [](const std::vector<double>& p) {
      return std::max_element(p.begin(), p.end()) - p.begin();
    };
    EXPECT_EQ(top(int8[i]), top(fp32[i])) << "test row " << i + 1;
  }
  EXPECT_GT(clear, 100u);
  EXPECT_GT(worst, 1e-6);  // the int8 layers ran
  EXPECT_LT(worst, 0.05);
}

TEST(QuantizeCli, BadValueIsRefused) {
  expect_refused("predict --model m --data d.jsonl --quantize fp16",
                 "--quantize: expected none or int8, got 'fp16'");
}

TEST(QuantizeCli, EvalNeedsAModelToQuantize) {
  expect_refused("eval --data x.tsv --predictions p.jsonl --out o --quantize int8",
                 "--quantize requires --model");
}

TEST(QuantizeCli, TrainingCommandsRefuseIt) {
  for (const std::string command :
       {"train --config c.json", "pretrain --config c.json", "quickstart", "recipe r.json"}) {
    expect_refused(command + " --quantize int8",
                   "does not take --quantize: int8 quantization is for inference only");
  }
}

TEST(QuantizeCli, BenchRefusesInt8TrainingStepsAndBf16) {
  expect_refused("bench --arch tiny --mode both --quantize int8",
                 "--quantize int8 is for inference only");
  expect_refused("bench --arch tiny --mode infer --bf16 --quantize int8",
                 "--quantize int8 and --bf16 are exclusive");
}

TEST(QuantizeCli, BenchTimesInt8Inference) {
  const auto r = run_cohex("-q bench --arch tiny --mode infer --steps 1 --quantize int8 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Json j = Json::parse(r.output.substr(r.output.find('{')));
  EXPECT_EQ(j.at("quantize"), "int8");
  EXPECT_FALSE(j.at("qengine").get<std::string>().empty());
  EXPECT_GT(j.at("infer_batch_s").get<double>(), 0.0);
}

}  // namespace
}  // namespace cohex
