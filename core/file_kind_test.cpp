#include "core/file_kind.h"

#include <gtest/gtest.h>

#include "core/file_util.h"
#include "tests/testing.h"

namespace cohex {
namespace {

const char* kTriplet =
    R"({"task_id": "boilWater-1", "plan_until_failure": ["Move to pot"], "action": "a", )"
    R"("observation": ["o"], "explanation": "e", "label": "E", "L_plan_exp": "E", )"
    R"("L_obs_exp": "E"})";

TEST(FileKind, JsonIsToldByTheKeysOfItsFirstRecord) {
  EXPECT_EQ(sniff_file_kind(std::string("[\n ") + kTriplet + "\n]"), FileKind::kTripletsArray);
  EXPECT_EQ(sniff_file_kind("[]"), FileKind::kTripletsArray);
  EXPECT_EQ(sniff_file_kind(std::string(kTriplet) + "\n" + kTriplet + "\n"),
            FileKind::kTripletsLines);
  // One line is JSON Lines too, not a config.
  EXPECT_EQ(sniff_file_kind(std::string(kTriplet) + "\n"), FileKind::kTripletsLines);
  EXPECT_EQ(sniff_file_kind("[{\"task_id\": \"a-1\", \"plan\": [], \"observations\": []}]"),
            FileKind::kEpisodes);
  EXPECT_EQ(sniff_file_kind("{\"premise\": \"p\", \"hypothesis\": \"h\", \"label\": \"E\"}\n"),
            FileKind::kPairsJsonl);
  EXPECT_EQ(sniff_file_kind("{\"premise\": \"p\", \"hypothesis\": \"h\"}\n"),
            FileKind::kTextPairsJsonl);
  EXPECT_EQ(sniff_file_kind("{\"task_id\": \"t\", \"label\": \"N\", \"probs\": {}}\n"),
            FileKind::kPredictions);
  EXPECT_EQ(sniff_file_kind("{\n  \"subsets\": {}\n}\n"), FileKind::kEvalReport);
  EXPECT_EQ(sniff_file_kind("{\n  \"count\": 10,\n  \"tasks_dir\": \"../tasks\"\n}"),
            FileKind::kGeneratorConfig);
  // A record missing a field is left to its reader, which names the field.
  EXPECT_EQ(sniff_file_kind("{\"premise\": \"p\", \"label\": \"E\"}\n"), FileKind::kJsonLinesOther);
  EXPECT_EQ(sniff_file_kind("{\"premise\": \"p\",\n"), FileKind::kJsonMalformed);
  EXPECT_EQ(sniff_file_kind("[{\"task_id\": "), FileKind::kJsonMalformed);
  EXPECT_EQ(sniff_file_kind("[1, 2]"), FileKind::kJsonOther);
}

TEST(FileKind, TextIsToldByItsFirstLine) {
  EXPECT_EQ(sniff_file_kind("task_id\ttask_type\tpremise_type\tpremise\thypothesis\tlabel\n"),
            FileKind::kSplitTsv);
  // Any column order, a byte-order mark and '\r\n' line ends.
  EXPECT_EQ(sniff_file_kind(
                "\xEF\xBB\xBFlabel\ttask_id\ttask_type\tpremise_type\tpremise\thypothesis\r\n"),
            FileKind::kSplitTsv);
  EXPECT_EQ(sniff_file_kind("premise\thypothesis\np\th\n"), FileKind::kTwoColumnTsv);
  EXPECT_EQ(sniff_file_kind("task_id,label\na-1,E\n"), FileKind::kCsv);
  EXPECT_EQ(sniff_file_kind("premise\tlabel\n"), FileKind::kTextOther);
  EXPECT_EQ(sniff_file_kind(" \n\t\n"), FileKind::kEmpty);
}

TEST(FileKind, MissingPathsAndWrongKindsAreSaidByName) {
  const auto dir = testing::make_temp_dir("file-kind");
  EXPECT_EQ(detect_file_kind((dir / "nope").string()), FileKind::kMissing);
  EXPECT_EQ(detect_file_kind(dir.string()), FileKind::kFolder);
  EXPECT_EQ(testing::user_error_of([&] { check_exists((dir / "run").string(), "--x", "folder"); }),
            "--x " + (dir / "run").string() + ": no such folder");
  EXPECT_EQ(testing::user_error_of([&] { check_exists(dir.string(), "--x"); }), "");
  EXPECT_EQ(
      wrong_kind_message("s.json", FileKind::kTripletsArray, "--predictions", kExpectedPredictions),
      "s.json is a datagen triplets file (JSON array); --predictions expects a predictions "
      "JSON Lines file (from cohex predict, cohex eval or cohex rules)");
  EXPECT_EQ(wrong_kind_message("a.csv", FileKind::kCsv, "", "x"),
            "a.csv is a comma-separated (CSV) file; expected x");
}

}  // namespace
}  // namespace cohex
