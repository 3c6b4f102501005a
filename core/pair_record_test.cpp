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

TEST(PairRecord, JsonLinesRoundTrip) {
  std::vector<PairRecord> pairs = {
      {"boilWater-1", "boil water", "plan", "To boil water, robot has this plan - a.", "h", "E"},
      {"nli:3c", "nli", "", "tab\tand \"quote\"\nnewline", "", "C"}};
  const std::string text = format_pairs_jsonl(pairs);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "{\"task_id\":\"boilWater-1\",\"task_type\":\"boil water\",\"premise_type\":\"plan\","
            "\"premise\":\"To boil water, robot has this plan - a.\",\"hypothesis\":\"h\","
            "\"label\":\"E\"}");
  auto back = parse_pairs_jsonl(text, "mem.jsonl");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].premise, pairs[1].premise);
  EXPECT_EQ(back[1].premise_type, "");
  EXPECT_EQ(format_pairs_jsonl(back), text);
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

// Errors that point the right way.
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

// One pairs format everywhere: labelled pairs as JSON Lines, chosen by content.
TEST(PairRecord, JsonLinesOfLabelledPairs) {
  const std::string text =
      "{\"task_id\": \"a\", \"task_type\": \"boil water\", \"premise_type\": \"plan\", "
      "\"premise\": \"p\", \"hypothesis\": \"h\", \"label\": \"E\", \"probs\": {\"E\": 1}}\n"
      "\n"
      "{\"premise\": \"p2\", \"hypothesis\": \"h2\", \"label\": \"C\"}\n";
  const auto pairs = parse_labelled_pairs("\xEF\xBB\xBF" + text, "p.jsonl");
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].task_type, "boil water");
  EXPECT_EQ(pairs[0].premise_type, "plan");
  EXPECT_EQ(pairs[1].hypothesis, "h2");
  EXPECT_EQ(pairs[1].label, "C");
  EXPECT_EQ(pairs[1].premise_type, "");
  // The TSV of the same pairs reads the same through the same entry point (a TSV names every
  // column, so the premise type is given there).
  auto complete = pairs;
  complete[1].premise_type = "observation";
  const auto tsv = parse_labelled_pairs(format_pairs_tsv(complete), "p.tsv");
  ASSERT_EQ(tsv.size(), 2u);
  EXPECT_EQ(tsv[0].task_id, "a");
  EXPECT_EQ(tsv[1].hypothesis, "h2");
}

TEST(PairRecord, JsonLinesErrorsNameLineAndField) {
  const auto error = [](const std::string& text) {
    return testing::user_error_of([&] { parse_pairs_jsonl(text, "p.jsonl"); });
  };
  EXPECT_EQ(error("{\"premise\": \"p\", \"hypothesis\": \"h\"}\n"),
            "p.jsonl: line 1: field \"label\" missing");
  EXPECT_EQ(error("\n{\"premise\": \"p\", \"hypothesis\": 3, \"label\": \"E\"}"),
            "p.jsonl: line 2: field \"hypothesis\" must be a string, got number");
  EXPECT_EQ(error("{\"premise\": \"p\", \"hypothesis\": \"h\", \"label\": \"X\"}"),
            "p.jsonl: line 1: field \"label\" must be one of E, N, C, got \"X\"");
  EXPECT_NE(error("{\"premise\": \"p\", \"hypothesis\": \"h\", \"label\": \"E\", "
                  "\"premise_type\": \"graph\"}")
                .find("premise_type\" must be plan or observation"),
            std::string::npos);
  EXPECT_NE(error("[1]").find("p.jsonl: line 1: expected a JSON object"), std::string::npos);
}

// Invalid UTF-8 is refused in a TSV as the JSON parser refuses it in JSON Lines.
TEST(PairRecord, InvalidUtf8IsRefusedInEveryFormat) {
  const std::string header = "task_id\ttask_type\tpremise_type\tpremise\thypothesis\tlabel\n";
  EXPECT_EQ(testing::user_error_of([&] {
              parse_pairs_tsv(header + "a\tb\tplan\tcaf\xC3\xA9 ok\tbad \xC3(\tE\n", "t.tsv");
            }),
            "t.tsv: line 2: field \"hypothesis\" is not valid UTF-8 (byte 5 of the field)");
  for (const char* bad : {"\xC0\xAF", "\xED\xA0\x80", "\xF4\x90\x80\x80", "\xE2\x82"}) {
    EXPECT_NE(testing::user_error_of([&] {
                parse_pairs_tsv(header + "a\tb\tplan\t" + bad + "\th\tE\n", "t.tsv");
              }).find("is not valid UTF-8"),
              std::string::npos)
        << bad;
  }
  EXPECT_NO_THROW(
      parse_pairs_tsv(header + "a\tb\tplan\t\xF0\x9F\xA4\x96 \xE2\x8A\xA5\th\tE\n", "t"));
  EXPECT_NE(testing::user_error_of([] {
              parse_pairs_jsonl(
                  "{\"premise\": \"bad \xC3(\", \"hypothesis\": \"h\", \"label\": \"E\"}",
                  "p.jsonl");
            }).find("p.jsonl: line 1"),
            std::string::npos);
}

TEST(PairRecord, TwoColumnFilesAreUnlabelledInput) {
  const TextPairRows two = parse_two_column_tsv("premise\thypothesis\np\th\n\"a\tb\"\tc\n", "t");
  ASSERT_TRUE(two.matched);
  ASSERT_EQ(two.pairs.size(), 2u);
  EXPECT_EQ(two.pairs[1].first, "a\tb");
  EXPECT_FALSE(parse_two_column_tsv(format_pairs_tsv({}), "t").matched);
  EXPECT_NE(testing::user_error_of([] {
              parse_two_column_tsv("premise\thypothesis\np\n", "t");
            }).find("t: line 2: expected 2 tab-separated fields"),
            std::string::npos);
  // Where labels are needed, a two-column file says what it is.
  EXPECT_NE(testing::user_error_of([] {
              parse_labelled_pairs("premise\thypothesis\np\th\n", "t");
            }).find("a two-column premise/hypothesis file holds no labels"),
            std::string::npos);
}

}  // namespace
}  // namespace cohex
