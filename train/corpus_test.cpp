// Pre-training corpora: the four file formats, held-out task types refused in pair
// files, and tokenisation with the flags masking needs.

#include "train/corpus.h"

#include <gtest/gtest.h>

#include "core/file_util.h"
#include "core/pair_record.h"
#include "model/tokenizer_deberta_v2.h"
#include "tests/testing.h"

namespace cohex::train {
namespace {
namespace fs = std::filesystem;

class CorpusTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_temp_dir("corpus"); }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    write_file_atomic(dir_ / name, text);
    return (dir_ / name).string();
  }

  std::string pairs_file(const std::string& task_type) {
    PairRecord p{"t-1", task_type, "plan", "Robot picks up egg.", "The robot dropped it.", "C"};
    const std::string path = (dir_ / (task_type + ".csv")).string();
    write_pairs_tsv(path, {p});
    return path;
  }

  fs::path dir_;
};

TEST_F(CorpusTest, ReadsTextJsonLinesAndPairFilesInOrder) {
  const std::string txt = write("a.txt", "first line\n\n  \nsecond line\r\n");
  const std::string jsonl =
      write("b.jsonl", "{\"text\": \"one\"}\n{\"text\": \"two\", \"text_pair\": \"three\"}\n");
  const std::string csv = pairs_file("boil water");
  std::vector<CorpusText> texts = read_corpus({txt, jsonl, csv}, {"make salad"});
  ASSERT_EQ(texts.size(), 5u);
  EXPECT_EQ(texts[0].text, "first line");
  EXPECT_EQ(texts[1].text, "second line");
  EXPECT_EQ(texts[1].source, txt + ":4");
  EXPECT_EQ(texts[3].text_pair, "three");
  EXPECT_EQ(texts[4].text, "Robot picks up egg.");
  EXPECT_EQ(texts[4].text_pair, "The robot dropped it.");
  EXPECT_EQ(texts[4].task_type, "boil water");
}

TEST_F(CorpusTest, BadInputIsRefusedNamingFileAndRecord) {
  const std::string csv = pairs_file("make salad");
  std::string e = testing::user_error_of([&] { read_corpus({csv}, {"make salad"}); });
  EXPECT_NE(e.find(csv + ": record 1"), std::string::npos) << e;
  EXPECT_NE(e.find("held out"), std::string::npos) << e;
  const std::string bad = write("c.jsonl", "{\"text\": \"ok\"}\n{\"txt\": \"typo\"}\n");
  e = testing::user_error_of([&] { read_corpus({bad}, {}); });
  EXPECT_NE(e.find(bad + ":2"), std::string::npos) << e;
  EXPECT_NE(e.find("missing required key \"text\""), std::string::npos) << e;
  e = testing::user_error_of([&] { read_corpus({(dir_ / "missing.txt").string()}, {}); });
  EXPECT_NE(e.find("missing.txt"), std::string::npos) << e;
}

TEST_F(CorpusTest, TokenisedExamplesMarkSpecialTokensAndWordStarts) {
  model::DebertaV2Tokenizer tokenizer(testing::fixtures_dir() / "deberta-v3-tiny");
  std::vector<CorpusText> texts = {{"Robot attempts to move", "", "", "x:1"},
                                   {"potato is on pan", "the robot dropped it", "", "x:2"}};
  TokenizedCorpus corpus = tokenize_corpus(texts, tokenizer, 0);
  ASSERT_EQ(corpus.size(), 2);
  // The pair equals encode_pair's ids.
  model::Encoding pair = tokenizer.encode_pair(texts[1].text, texts[1].text_pair, 0);
  EXPECT_EQ(corpus.length(1), static_cast<int64_t>(pair.input_ids.size()));
  TokenizedCorpus::Batch b = corpus.batch({0, 1}, tokenizer.pad_id(), /*with_token_types=*/true);
  const int64_t seq = b.inputs.input_ids.size(1);
  EXPECT_EQ(seq, corpus.length(1));
  for (int64_t j = 0; j < seq; ++j) {
    EXPECT_EQ(b.inputs.input_ids[1][j].item<int64_t>(), pair.input_ids[static_cast<size_t>(j)]);
  }
  // Row 0: [CLS] ▁ R obot ▁attempt s ▁to ▁ move [SEP] then padding.
  const int64_t n0 = corpus.length(0);
  EXPECT_FALSE(b.maskable[0][0].item<bool>());
  EXPECT_FALSE(b.maskable[0][n0 - 1].item<bool>());
  for (int64_t j = n0; j < seq; ++j) {
    EXPECT_FALSE(b.maskable[0][j].item<bool>());
    EXPECT_EQ(b.inputs.attention_mask[0][j].item<int64_t>(), 0);
    EXPECT_EQ(b.word_index[0][j].item<int64_t>(), -1);
  }
  std::vector<std::string> tokens = tokenizer.tokenize(texts[0].text);
  ASSERT_EQ(static_cast<int64_t>(tokens.size()), n0 - 2);
  int64_t expected_word = -1;
  for (size_t i = 0; i < tokens.size(); ++i) {
    if (i == 0 || tokens[i].rfind("\xe2\x96\x81", 0) == 0) ++expected_word;
    EXPECT_TRUE(b.maskable[0][static_cast<int64_t>(i) + 1].item<bool>());
    EXPECT_EQ(b.word_index[0][static_cast<int64_t>(i) + 1].item<int64_t>(), expected_word)
        << tokens[i];
  }
  EXPECT_EQ(expected_word, 3);  // Robot, attempts, to, move
  // Truncation keeps [CLS] and [SEP].
  TokenizedCorpus short_corpus = tokenize_corpus({texts[0]}, tokenizer, 5);
  EXPECT_EQ(short_corpus.length(0), 5);
}

}  // namespace
}  // namespace cohex::train
