#include "core/nli_corpus.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/testing.h"

namespace cohex {
namespace {

// Lines in the layouts the corpora ship (field names and label words as in MNLI 1.0, SNLI 1.0
// and ANLI v1.0), with made-up sentences.
TEST(NliCorpus, ReadsMnliSnliAnliAndCohexLines) {
  const std::string text =
      "{\"annotator_labels\": [\"neutral\"], \"genre\": \"fiction\", \"gold_label\": "
      "\"neutral\", \"pairID\": \"1n\", \"sentence1\": \"A cat sits.\", \"sentence1_parse\": "
      "\"(ROOT)\", \"sentence2\": \"The cat is old.\"}\n"
      "{\"gold_label\": \"-\", \"pairID\": \"2\", \"sentence1\": \"x\", \"sentence2\": \"y\"}\n"
      "\n"
      "{\"gold_label\": \"Contradiction\", \"pairID\": \"3c\", \"sentence1\": \"A dog runs.\", "
      "\"sentence2\": \"No dog moves.\"}\n"
      "{\"uid\": \"a1\", \"premise\": \"It rained.\", \"hypothesis\": \"It was wet.\", \"label\": "
      "\"e\", \"reason\": \"\"}\n"
      "{\"premise\": \"p\", \"hypothesis\": \"h\", \"label\": \"C\", \"task_type\": \"make "
      "salad\"}\n";
  const NliCorpus c = parse_nli_jsonl(text, "dir/mnli.jsonl");
  EXPECT_EQ(c.skipped, 1);
  ASSERT_EQ(c.pairs.size(), 4u);
  EXPECT_EQ(c.pairs[0].premise, "A cat sits.");
  EXPECT_EQ(c.pairs[0].hypothesis, "The cat is old.");
  EXPECT_EQ(c.pairs[0].label, "N");
  EXPECT_EQ(c.pairs[0].task_id, "nli:1n");
  EXPECT_EQ(c.pairs[0].task_type, "nli");
  EXPECT_EQ(c.pairs[0].premise_type, "");
  EXPECT_EQ(c.pairs[1].label, "C");
  EXPECT_EQ(c.pairs[2].label, "E");
  EXPECT_EQ(c.pairs[2].task_id, "nli:a1");
  EXPECT_EQ(c.pairs[3].label, "C");
  EXPECT_EQ(c.pairs[3].task_type, "make salad");  // kept: the recipe refuses held-out types
  // No id field: the file and the line.
  EXPECT_EQ(c.pairs[3].task_id, "nli:mnli.jsonl:6");
}

TEST(NliCorpus, ErrorsNameTheLineAndTheField) {
  auto expect_error = [](const std::string& text, const std::string& part) {
    const std::string e = testing::user_error_of([&] { parse_nli_jsonl(text, "c.jsonl"); });
    EXPECT_NE(e.find(part), std::string::npos) << "error: " << e << "\nexpected: " << part;
  };
  expect_error("{\"gold_label\": 0, \"sentence1\": \"a\", \"sentence2\": \"b\"}\n",
               "c.jsonl: line 1: field \"gold_label\" is a number");
  expect_error("{\"label\": \"maybe\", \"premise\": \"a\", \"hypothesis\": \"b\"}\n",
               "line 1: field \"label\" must be entailment, neutral or contradiction");
  expect_error("{\"premise\": \"a\", \"label\": \"n\"}\n{\"x\": 1}\n",
               "line 1: no hypothesis (expected a field \"sentence2\" or "
               "\"hypothesis\")");
  expect_error("{\"sentence1\": \"a\", \"sentence2\": \"b\"}\n", "line 1: no label");
  expect_error("{\"gold_label\": \"neutral\", \"sentence1\": 3, \"sentence2\": \"b\"}\n",
               "field \"sentence1\" must be a string");
  expect_error("{\"gold_label\": \"-\", \"sentence1\": \"a\", \"sentence2\": \"b\"}\n",
               "c.jsonl: no labelled NLI pairs (1 line(s) without a gold label)");
  expect_error("not json\n", "c.jsonl: line 1");
}

}  // namespace
}  // namespace cohex
