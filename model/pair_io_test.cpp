#include "model/pair_io.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/file_util.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {

// predict and tokenize read the same JSON Lines as eval and train, through the one
// core reader, so a byte-order mark and blank lines are handled the same way.
TEST(ReadPairRows, JsonLinesWithABomAndBlankLines) {
  const auto dir = testing::make_temp_dir("pair_io");
  const auto path = dir / "pairs.jsonl";
  write_file_atomic(
      path,
      "\xEF\xBB\xBF{\"premise\": \"p1\", \"hypothesis\": \"h1\", \"task_id\": \"t\"}\n\n"
      "{\"premise\": \"p2\", \"hypothesis\": \"h2\", \"probs\": {\"E\": 1}}\n");
  const auto rows = read_pair_rows(path);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].premise, "p1");
  EXPECT_EQ(rows[0].task_id, "t");
  EXPECT_EQ(rows[1].hypothesis, "h2");
  write_file_atomic(path, "{\"premise\": \"p1\", \"hypothesis\": \"h1\"}\n{\"premise\": 3}\n");
  try {
    read_pair_rows(path);
    FAIL() << "a premise that is not a string was accepted";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("pairs.jsonl: line 2: field \"premise\""),
              std::string::npos)
        << e.what();
  }
}

TEST(ReadPairRows, TwoColumnTsvWithABom) {
  const auto dir = testing::make_temp_dir("pair_io");
  const auto path = dir / "pairs.tsv";
  write_file_atomic(path, "\xEF\xBB\xBFpremise\thypothesis\nthe plan\tthe text\n");
  const auto rows = read_pair_rows(path);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].premise, "the plan");
  EXPECT_EQ(rows[0].hypothesis, "the text");
}

}  // namespace
}  // namespace cohex::model
