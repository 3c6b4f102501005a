// RoBERTa against transformers 4.27 (roberta-tiny.golden.json): tokenizer and model.

#include <gtest/gtest.h>

#include "core/json_fields.h"
#include "model/tokenizer_roberta.h"
#include "tests/hf_golden.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {

TEST(RobertaGolden, TokenizerMatchesEveryCase) {
  auto dir = testing::fixtures_dir();
  Json golden = read_json_file((dir / "roberta-tiny.golden.json").string());
  RobertaTokenizer tokenizer(dir / "roberta-tiny");
  const auto& cases = golden.at("cases");
  ASSERT_GE(cases.size(), 15u);
  for (size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    Encoding e = tokenizer.encode_pair(c.at("premise").get<std::string>(),
                                       c.at("hypothesis").get<std::string>(), 0);
    EXPECT_EQ(e.tokens, c.at("tokens").get<std::vector<std::string>>()) << "case " << i;
    EXPECT_EQ(e.input_ids, c.at("input_ids").get<std::vector<long long>>()) << "case " << i;
    if (!c.at("token_type_ids").is_null()) {
      EXPECT_EQ(e.token_type_ids, c.at("token_type_ids").get<std::vector<long long>>())
          << "case " << i;
    }
  }
}

TEST(RobertaGolden, LogitsAndHiddenStatesMatchEveryCase) {
  testing::GoldenModel g("roberta-tiny");
  testing::expect_golden_cases(g);
}

TEST(RobertaGolden, PaddedBatchMatches) {
  testing::GoldenModel g("roberta-tiny");
  testing::expect_golden_padded_batch(g);
}

TEST(RobertaGolden, SafetensorsAndPytorchBinGiveIdenticalLogits) {
  testing::GoldenModel g("roberta-tiny");
  testing::expect_safetensors_equals_bin(g);
}

}  // namespace
}  // namespace cohex::model
