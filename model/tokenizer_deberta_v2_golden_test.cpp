// DebertaV2Tokenizer against transformers 4.27 (deberta-v3-tiny.golden.json): every case's
// tokens, input_ids and token_type_ids, and longest_first truncation to 24 tokens.

#include <gtest/gtest.h>

#include "core/json_fields.h"
#include "model/tokenizer_deberta_v2.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {

class DebertaTokenizerGolden : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::fixtures_dir();
    golden_ = read_json_file((dir_ / "deberta-v3-tiny.golden.json").string());
    tokenizer_ = std::make_unique<DebertaV2Tokenizer>(dir_ / "deberta-v3-tiny");
  }
  std::filesystem::path dir_;
  Json golden_;
  std::unique_ptr<DebertaV2Tokenizer> tokenizer_;
};

TEST_F(DebertaTokenizerGolden, EveryCaseMatches) {
  const auto& cases = golden_.at("cases");
  ASSERT_GE(cases.size(), 15u);
  for (size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    Encoding e = tokenizer_->encode_pair(c.at("premise").get<std::string>(),
                                         c.at("hypothesis").get<std::string>(), 0);
    EXPECT_EQ(e.tokens, c.at("tokens").get<std::vector<std::string>>()) << "case " << i;
    EXPECT_EQ(e.input_ids, c.at("input_ids").get<std::vector<long long>>()) << "case " << i;
    EXPECT_EQ(e.token_type_ids, c.at("token_type_ids").get<std::vector<long long>>())
        << "case " << i;
  }
}

TEST_F(DebertaTokenizerGolden, TruncationLongestFirst24) {
  // The golden ids are case 0 (69 + 21 text tokens) truncated to max_length 24: 11 + 10 tokens
  // survive, the tie going to the first sequence as truncate_sequences does.
  const auto& c = golden_.at("cases")[0];
  Encoding e = tokenizer_->encode_pair(c.at("premise").get<std::string>(),
                                       c.at("hypothesis").get<std::string>(), 24);
  EXPECT_EQ(e.input_ids, golden_.at("truncation_longest_first_24").get<std::vector<long long>>());
  EXPECT_EQ(e.tokens.size(), e.input_ids.size());
  EXPECT_EQ(e.token_type_ids.size(), e.input_ids.size());
}

TEST_F(DebertaTokenizerGolden, SpecialTokensAndMask) {
  // [MASK] is absent from spm.model, so it takes the id after the SentencePiece vocabulary.
  EXPECT_EQ(tokenizer_->token_to_id("[MASK]"), 400);
  EXPECT_EQ(tokenizer_->pad_id(), 0);
  // Special tokens inside text are kept whole and swallow the whitespace around them.
  auto tokens = tokenizer_->tokenize("robot [MASK] pot [SEP]");
  ASSERT_GE(tokens.size(), 3u);
  EXPECT_NE(std::find(tokens.begin(), tokens.end(), "[MASK]"), tokens.end());
  EXPECT_EQ(tokens.back(), "[SEP]");
  auto plain = tokenizer_->tokenize("robot");
  auto with_mask = tokenizer_->tokenize("robot   [MASK]");
  ASSERT_EQ(with_mask.size(), plain.size() + 1);
  EXPECT_TRUE(std::equal(plain.begin(), plain.end(), with_mask.begin()));
}

}  // namespace
}  // namespace cohex::model
