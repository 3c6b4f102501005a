// `--quantize` refused where it does not apply, with exit 2 and a message saying why: a bad
// value, eval without --model, the commands that train, and bench's training step or bf16. (Its
// effect on predict's logits: tests/predict_integration_test.cpp; on the models:
// model/quantize_golden_test.cpp.)

#include <gtest/gtest.h>

#include <string>

#include "core/json_fields.h"
#include "tests/testing.h"

namespace cohex {
namespace {

using testing::run_cohex;

// `cohex <args>` exits 2 saying `message`.
void expect_refused(const std::string& args, const std::string& message) {
  const auto r = run_cohex(args);
  EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
  EXPECT_NE(r.output.find(message), std::string::npos) << args << ": " << r.output;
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
