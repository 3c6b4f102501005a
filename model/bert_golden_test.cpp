// BERT against transformers 4.27 (bert-tiny.golden.json): tokenizer and model.

#include <gtest/gtest.h>

#include "core/json_fields.h"
#include "model/tokenizer_bert.h"
#include "tests/hf_golden.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {

TEST(BertGolden, TokenizerMatchesEveryCase) {
  auto dir = testing::fixtures_dir();
  Json golden = read_json_file((dir / "bert-tiny.golden.json").string());
  BertTokenizer tokenizer(dir / "bert-tiny");
  const auto& cases = golden.at("cases");
  ASSERT_GE(cases.size(), 15u);
  for (size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    Encoding e = tokenizer.encode_pair(c.at("premise").get<std::string>(),
                                       c.at("hypothesis").get<std::string>(), 0);
    EXPECT_EQ(e.tokens, c.at("tokens").get<std::vector<std::string>>()) << "case " << i;
    EXPECT_EQ(e.input_ids, c.at("input_ids").get<std::vector<long long>>()) << "case " << i;
    EXPECT_EQ(e.token_type_ids, c.at("token_type_ids").get<std::vector<long long>>())
        << "case " << i;
  }
}

TEST(BertGolden, LogitsAndHiddenStatesMatchEveryCase) {
  testing::GoldenModel g("bert-tiny");
  testing::expect_golden_cases(g);
}

TEST(BertGolden, PaddedBatchMatches) {
  testing::GoldenModel g("bert-tiny");
  testing::expect_golden_padded_batch(g);
}

TEST(BertGolden, SafetensorsAndPytorchBinGiveIdenticalLogits) {
  testing::GoldenModel g("bert-tiny");
  testing::expect_safetensors_equals_bin(g);
}

}  // namespace
}  // namespace cohex::model
