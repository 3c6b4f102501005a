#include "core/pair_record.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/testing.h"

namespace cohex {
namespace {

TEST(PairRecord, QuotesLikePandas) {
  EXPECT_EQ(quote_tsv_field("plain text, with commas"), "plain text, with commas");
  EXPECT_EQ(quote_tsv_field("tab\there"), "\"tab\there\"");
  EXPECT_EQ(quote_tsv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(quote_tsv_field("two\nlines"), "\"two\nlines\"");
}

TEST(PairRecord, RoundTrip) {
  std::vector<PairRecord> pairs = {
      {"boilWater-1", "boil water", "plan", "To boil water, robot has this plan - a.", "h", "E"},
      {"x-2", "x", "observation", "tab\tand \"quote\"\nnewline", "", "C"}};
  std::string text = format_pairs_tsv(pairs);
  auto back = parse_pairs_tsv(text, "mem.tsv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].premise, pairs[1].premise);
  EXPECT_EQ(back[1].hypothesis, "");
  EXPECT_EQ(back[0].task_type, "boil water");
  EXPECT_EQ(format_pairs_tsv(back), text);
}

TEST(PairRecord, BadLabelNamesLine) {
  std::string text =
      "task_id\ttask_type\tpremise_type\tpremise\thypothesis\tlabel\n"
      "a\tb\tplan\tp\th\tQ\n";
  try {
    parse_pairs_tsv(text, "bad.tsv");
    FAIL() << "expected UserError";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.tsv: line 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("\"label\""), std::string::npos) << e.what();
  }
}

TEST(PairRecord, MissingColumnIsAnError) {
  EXPECT_THROW(parse_pairs_tsv("task_id\tlabel\n", "x.tsv"), UserError);
  EXPECT_THROW(parse_pairs_tsv("", "x.tsv"), UserError);
}

// Issue 22, item 4: errors that point the right way.
std::string parse_error(const std::string& text) {
  return testing::user_error_of([&] { parse_pairs_tsv(text, "in.csv"); });
}

TEST(PairRecord, AByteOrderMarkIsAccepted) {
  const std::string text =
      "\xEF\xBB\xBFtask_id\ttask_type\tpremise_type\tpremise\thypothesis\tlabel\n"
      "a\tb\tplan\tp\th\tE\n";
  auto rows = parse_pairs_tsv(text, "bom.tsv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].task_id, "a");
}

TEST(PairRecord, CommaSeparatedAndJsonFilesAreNamedAsSuch) {
  EXPECT_NE(parse_error("task_id,task_type,premise_type,premise,hypothesis,label\na,b,plan,p,h,E\n")
                .find("expected tab-separated columns, found commas"),
            std::string::npos);
  EXPECT_NE(parse_error("{\"premise\": \"p\", \"hypothesis\": \"h\"}\n").find("found JSON"),
            std::string::npos);
}

}  // namespace
}  // namespace cohex
