// Unit tests of the tokenizers on small hand-made vocabularies (the golden tests cover the
// fixture models): truncation, WordPiece, BasicTokenizer, special and added tokens, GPT-2
// pre-tokenisation and BPE, DeBERTa's options, load_tokenizer and save.

#include "model/tokenizer.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/file_util.h"
#include "model/tokenizer_bert.h"
#include "model/tokenizer_deberta_v2.h"
#include "model/tokenizer_roberta.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {

namespace fs = std::filesystem;
using Tokens = std::vector<std::string>;

TEST(TruncateLongestFirst, RemovesFromTheLongerAndTiesFromTheSecond) {
  std::vector<int> a{1, 2, 3, 4, 5}, b{6, 7, 8};
  truncate_longest_first(&a, &b, 4);
  // 5/3 -> 4/3 -> 3/3 -> 3/2 (tie: second) -> 2/2.
  EXPECT_EQ(a, (std::vector<int>{1, 2}));
  EXPECT_EQ(b, (std::vector<int>{6, 7}));

  std::vector<int> c{1, 2}, d{3, 4, 5, 6, 7, 8};
  truncate_longest_first(&c, &d, 5);
  EXPECT_EQ(c, (std::vector<int>{1, 2}));
  EXPECT_EQ(d, (std::vector<int>{3, 4, 5}));

  std::vector<int> e{1, 2}, f{3};
  truncate_longest_first(&e, &f, 10);  // within budget: unchanged
  EXPECT_EQ(e.size() + f.size(), 3u);
  truncate_longest_first(&e, &f, -2);  // specials alone exceed the budget: both emptied
  EXPECT_TRUE(e.empty());
  EXPECT_TRUE(f.empty());
}

// A BERT folder with a tiny vocabulary and an optional tokenizer_config.json.
fs::path bert_dir(const std::string& tokenizer_config = "", const std::string& added = "") {
  fs::path dir = testing::make_temp_dir("bert-vocab");
  const char* vocab[] = {"[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]", "un",   "##aff", "##able",
                         "cafe",  "cafe",  "hi",    "!",     "中",     "文",   "robot", "Robot",
                         "a",     "##b",   "x",     "##x",   "mug",    "<obj>"};
  std::string text;
  for (const char* v : vocab) text += std::string(v) + "\n";
  write_file_atomic(dir / "vocab.txt", text);
  write_file_atomic(dir / "config.json", "{\"model_type\": \"bert\"}");
  if (!tokenizer_config.empty()) write_file_atomic(dir / "tokenizer_config.json", tokenizer_config);
  if (!added.empty()) write_file_atomic(dir / "added_tokens.json", added);
  return dir;
}

TEST(BertTokenizer, WordPieceGreedyLongestMatch) {
  BertTokenizer t(bert_dir());
  EXPECT_EQ(t.wordpiece("unaffable"), (Tokens{"un", "##aff", "##able"}));
  EXPECT_EQ(t.wordpiece("ab"), (Tokens{"a", "##b"}));
  EXPECT_EQ(t.wordpiece("abz"), (Tokens{"[UNK]"}));  // one uncovered piece spoils the word
  EXPECT_EQ(t.wordpiece(std::string(100, 'x')).size(), 100u);
  EXPECT_EQ(t.wordpiece(std::string(101, 'x')), (Tokens{"[UNK]"}));  // > 100 characters
}

TEST(BertTokenizer, BasicTokenizerCleansLowersAndSplits) {
  BertTokenizer t(bert_dir());
  EXPECT_EQ(t.basic_tokenize(" Café\tHI!\u00a0中文x\x01y\u200b "),
            (Tokens{"cafe", "hi", "!", "中", "文", "xy"}));
  EXPECT_EQ(t.basic_tokenize("a.b,c"), (Tokens{"a", ".", "b", ",", "c"}));
  EXPECT_EQ(t.basic_tokenize("$5^`"), (Tokens{"$", "5", "^", "`"}));  // ASCII symbols split
  EXPECT_EQ(t.basic_tokenize("[MASK]"), (Tokens{"[MASK]"}));          // special: not split
  EXPECT_EQ(t.tokenize("Robot  [MASK] mug"), (Tokens{"robot", "[MASK]", "mug"}));
  Encoding e = t.encode_pair("Robot", "", 0);
  EXPECT_EQ(e.tokens, (Tokens{"[CLS]", "robot", "[SEP]", "[SEP]"}));
  EXPECT_EQ(e.input_ids, (std::vector<long long>{2, 14, 3, 3}));
  EXPECT_EQ(e.token_type_ids, (std::vector<long long>{0, 0, 0, 1}));
  EXPECT_EQ(t.pad_id(), 0);
}

TEST(BertTokenizer, CasedConfigKeepsCaseAndAccents) {
  BertTokenizer cased(bert_dir("{\"do_lower_case\": false}"));
  EXPECT_EQ(cased.basic_tokenize("Robot Café"), (Tokens{"Robot", "Café"}));
  EXPECT_EQ(cased.tokenize("Robot"), (Tokens{"Robot"}));
  BertTokenizer stripped(bert_dir("{\"do_lower_case\": false, \"strip_accents\": true}"));
  EXPECT_EQ(stripped.basic_tokenize("Café"), (Tokens{"Cafe"}));
  BertTokenizer no_strip(bert_dir("{\"do_lower_case\": true, \"strip_accents\": false}"));
  EXPECT_EQ(no_strip.basic_tokenize("CAFÉ"), (Tokens{"café"}));
  BertTokenizer no_cjk(bert_dir("{\"tokenize_chinese_chars\": false}"));
  EXPECT_EQ(no_cjk.basic_tokenize("中文"), (Tokens{"中文"}));
}

TEST(BertTokenizer, AddedTokensAreNeverSplitAndGetTheirIds) {
  // Vocabulary of 21 distinct tokens ("cafe" repeats), so the first added id is 21.
  BertTokenizer t(bert_dir("", "{\"<new>\": 21}"));
  EXPECT_EQ(t.size(), 22);
  EXPECT_EQ(t.token_to_id("<new>"), 21);
  EXPECT_EQ(t.tokenize("mug<new> mug"), (Tokens{"mug", "<new>", "mug"}));
  EXPECT_THROW(BertTokenizer(bert_dir("", "{\"<new>\": 30}")), UserError);
}

TEST(BertTokenizer, SpecialTokensFromTheFolderFiles) {
  fs::path dir = bert_dir("{\"unk_token\": \"[UNK]\", \"mask_token\": \"<obj>\"}");
  BertTokenizer t(dir);
  EXPECT_EQ(t.special_tokens().mask->content, "<obj>");
  EXPECT_EQ(t.tokenize("a <obj> b"), (Tokens{"a", "<obj>", "[UNK]"}));
  // special_tokens_map.json overrides tokenizer_config.json.
  write_file_atomic(dir / "special_tokens_map.json", "{\"mask_token\": \"[MASK]\"}");
  BertTokenizer t2(dir);
  EXPECT_EQ(t2.special_tokens().mask->content, "[MASK]");
  EXPECT_THROW(BertTokenizer(bert_dir("{\"unk_token\": \"<nope>\"}")), UserError);
  EXPECT_THROW(BertTokenizer(bert_dir("{\"do_lower_case\": \"yes\"}")), UserError);
}

TEST(RobertaTokenizer, Gpt2PreTokenisation) {
  EXPECT_EQ(RobertaTokenizer::pre_tokenize("Hello  world's  test\n"),
            (Tokens{"Hello", " ", " world", "'s", " ", " test", "\n"}));
  EXPECT_EQ(RobertaTokenizer::pre_tokenize("don't I'LL we'll"),
            (Tokens{"don", "'t", " I", "'", "LL", " we", "'ll"}));
  EXPECT_EQ(RobertaTokenizer::pre_tokenize("a1b 123 x!!? (c)"),
            (Tokens{"a", "1", "b", " 123", " x", "!!?", " (", "c", ")"}));
  EXPECT_EQ(RobertaTokenizer::pre_tokenize("café 日本語  "), (Tokens{"café", " 日本語", "  "}));
  EXPECT_EQ(RobertaTokenizer::pre_tokenize("\ta\t\tb"), (Tokens{"\t", "a", "\t", "\t", "b"}));
  EXPECT_EQ(RobertaTokenizer::pre_tokenize(" —“q”"), (Tokens{" —“", "q", "”"}));
  EXPECT_TRUE(RobertaTokenizer::pre_tokenize("").empty());
}

fs::path roberta_dir(const std::string& tokenizer_config = "") {
  fs::path dir = testing::make_temp_dir("roberta-vocab");
  // Byte-level symbols: "Ġ" is the space byte.
  write_file_atomic(dir / "vocab.json",
                    "{\"<s>\": 0, \"<pad>\": 1, \"</s>\": 2, \"<unk>\": 3, \"<mask>\": 4, "
                    "\"h\": 5, \"e\": 6, \"l\": 7, \"o\": 8, \"Ġ\": 9, \"he\": 10, \"ll\": 11, "
                    "\"hell\": 12, \"hello\": 13, \"Ġh\": 14, \"Ġhello\": 15}");
  // Ranks: "l l" before "h e", so "hello" merges ll first; the last line is dropped if the file
  // does not end with a newline (GPT2Tokenizer reads split("\n")[1:-1]).
  write_file_atomic(dir / "merges.txt",
                    "#version: 0.2\nl l\nh e\nhe ll\nhell o\nĠ h\nĠh ello\nĠ hello\n");
  write_file_atomic(dir / "config.json", "{\"model_type\": \"roberta\"}");
  if (!tokenizer_config.empty()) write_file_atomic(dir / "tokenizer_config.json", tokenizer_config);
  return dir;
}

TEST(RobertaTokenizer, BpeMergesByRank) {
  RobertaTokenizer t(roberta_dir());
  EXPECT_EQ(t.bpe("hello"), (Tokens{"hello"}));
  EXPECT_EQ(t.bpe("hel"), (Tokens{"he", "l"}));
  // The lowest rank merges first, wherever it is: "h e" (1) before "Ġ h" (4).
  EXPECT_EQ(t.bpe("Ġhe"), (Tokens{"Ġ", "he"}));
  EXPECT_EQ(t.bpe("Ġhello"), (Tokens{"Ġhello"}));
  EXPECT_EQ(t.tokenize("hello hello"), (Tokens{"hello", "Ġhello"}));
  Encoding e = t.encode_pair("hello", "he", 0);
  EXPECT_EQ(e.tokens, (Tokens{"<s>", "hello", "</s>", "</s>", "he", "</s>"}));
  EXPECT_EQ(e.input_ids, (std::vector<long long>{0, 13, 2, 2, 10, 2}));
  EXPECT_EQ(e.token_type_ids, (std::vector<long long>(6, 0)));
  EXPECT_EQ(t.pad_id(), 1);
  // Truncation to 6 = 4 specials + 2 text tokens.
  Encoding cut = t.encode_pair("hello hello", "he", 6);
  EXPECT_EQ(cut.input_ids, (std::vector<long long>{0, 13, 2, 2, 10, 2}));
}

TEST(RobertaTokenizer, MaskSwallowsTheSpaceBeforeItOnly) {
  RobertaTokenizer t(roberta_dir());
  EXPECT_EQ(t.tokenize("hello <mask> hello"), (Tokens{"hello", "<mask>", "Ġhello"}));
  // </s> is an AddedToken without lstrip/rstrip: the spaces stay with the text.
  EXPECT_EQ(t.tokenize("hello </s> he"), (Tokens{"hello", "Ġ", "</s>", "Ġ", "he"}));
  RobertaTokenizer prefixed(roberta_dir("{\"add_prefix_space\": true}"));
  EXPECT_EQ(prefixed.tokenize("hello"), (Tokens{"Ġhello"}));
}

TEST(DebertaV2Tokenizer, LowerCaseAndSplitByPunct) {
  fs::path src = testing::fixtures_dir() / "deberta-v3-tiny";
  DebertaV2Tokenizer plain(src);
  fs::path dir = testing::make_temp_dir("deberta");
  fs::copy_file(src / "spm.model", dir / "spm.model");
  write_file_atomic(dir / "tokenizer_config.json",
                    "{\"do_lower_case\": true, \"split_by_punct\": true}");
  DebertaV2Tokenizer t(dir);
  // Lower-casing happens before SentencePiece, and spares special tokens.
  EXPECT_EQ(t.tokenize("ROBOT [SEP]"), plain.tokenize("robot [SEP]"));
  // split_by_punct encodes each punctuation character, and each run between, on its own.
  Tokens want;
  for (const char* w : {"robot", ",", "pot", "(", " clean", ")"}) {
    for (auto& p : plain.tokenize(w)) want.push_back(p);
  }
  EXPECT_EQ(t.tokenize("robot,pot( clean)"), want);
  EXPECT_NE(plain.tokenize("robot,pot( clean)"), want);
}

TEST(LoadTokenizer, DispatchesOnModelTypeAndSaves) {
  fs::path dir = roberta_dir();
  auto t = load_tokenizer(dir);
  ASSERT_NE(dynamic_cast<RobertaTokenizer*>(t.get()), nullptr);
  fs::path out = testing::make_temp_dir("saved");
  t->save(out);
  EXPECT_EQ(read_file(out / "vocab.json"), read_file(dir / "vocab.json"));
  EXPECT_EQ(read_file(out / "merges.txt"), read_file(dir / "merges.txt"));
  write_file_atomic(out / "config.json", "{\"model_type\": \"roberta\"}");
  auto again = load_tokenizer(out);
  EXPECT_EQ(again->encode_pair("hello", "he", 0).input_ids,
            t->encode_pair("hello", "he", 0).input_ids);

  fs::path bad = testing::make_temp_dir("gpt");
  write_file_atomic(bad / "config.json", "{\"model_type\": \"gpt2\"}");
  EXPECT_THROW(load_tokenizer(bad), UserError);
  EXPECT_THROW(load_tokenizer(testing::make_temp_dir("empty")), UserError);
  EXPECT_THROW(BertTokenizer(testing::make_temp_dir("novocab")), UserError);
}

}  // namespace
}  // namespace cohex::model
