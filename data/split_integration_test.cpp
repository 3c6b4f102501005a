// `cohex split` on the authors' data reproduces their preprocessed/{train,val,test}.csv byte
// for byte, and `cohex data stats` reads the results.

#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;

size_t data_rows(const std::string& text) {
  size_t lines = 0;
  for (char c : text) lines += c == '\n';
  return lines - 1;  // header
}

void expect_authors_split(const std::string& robofail_name) {
  const fs::path coexp = testing::coexp_dir();
  const fs::path out = testing::make_temp_dir("split") / "out";
  auto r = testing::run_cohex(
      "split --rf " + testing::shell_quote((coexp / robofail_name).string()) + " --cf " +
      testing::shell_quote((coexp / "CounterFactual_generated.json").string()) + " --out " +
      testing::shell_quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::pair<const char*, size_t> files[] = {
      {"train.csv", 1022}, {"val.csv", 114}, {"test.csv", 364}};
  for (const auto& [name, rows] : files) {
    const std::string ours = read_file(out / name);
    const std::string theirs = read_file(coexp / "preprocessed" / name);
    EXPECT_EQ(data_rows(ours), rows) << name;
    // Not EXPECT_EQ on the texts: a mismatch would print 300 KB.
    EXPECT_TRUE(ours == theirs) << robofail_name << ": " << name
                                << " differs from the authors' file";
  }
  Json info = parse_json(read_file(out / "run_info.json"), "run_info.json");
  EXPECT_EQ(info["seed"], 0);
  EXPECT_EQ(info["config"]["rows"]["test"], 364);
  EXPECT_NE(info["command"].get<std::string>().find("cohex split"), std::string::npos);
}

// make_splits.py reads RoboFail_generated_w_SRL.json.
TEST(SplitIntegration, AuthorsSplitFromSrlFile) {
  expect_authors_split("RoboFail_generated_w_SRL.json");
}

// The file without SRL holds the same records and gives the same split.
TEST(SplitIntegration, AuthorsSplitFromPlainFile) {
  expect_authors_split("RoboFail_generated.json");
}

TEST(SplitIntegration, OtherSeedDiffersButKeepsSizes) {
  const fs::path coexp = testing::coexp_dir();
  const fs::path out = testing::make_temp_dir("split-seed") / "out";
  auto r = testing::run_cohex(
      "split --seed 1 --rf " + testing::shell_quote((coexp / "RoboFail_generated.json").string()) +
      " --cf " + testing::shell_quote((coexp / "CounterFactual_generated.json").string()) +
      " --out " + testing::shell_quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string train = read_file(out / "train.csv");
  EXPECT_EQ(data_rows(train), 1022u);
  EXPECT_FALSE(train == read_file(coexp / "preprocessed" / "train.csv"));
}

TEST(SplitIntegration, NoUnseenTasksMovesThemIntoThePool) {
  const fs::path coexp = testing::coexp_dir();
  const fs::path out = testing::make_temp_dir("split-unseen") / "out";
  auto r = testing::run_cohex(
      "split --unseen-tasks '' --rf " +
      testing::shell_quote((coexp / "RoboFail_generated.json").string()) + " --cf " +
      testing::shell_quote((coexp / "CounterFactual_generated.json").string()) + " --out " +
      testing::shell_quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The older spelling --unseen-tasks still works, with a warning.
  EXPECT_NE(r.output.find("--unseen-tasks is deprecated; use --unseen-task-types"),
            std::string::npos)
      << r.output;
  // 1500 pairs: test = ceil(0.2 * 1500) = 300, val = ceil(0.1 * 1200) = 120.
  EXPECT_EQ(data_rows(read_file(out / "test.csv")), 300u);
  EXPECT_EQ(data_rows(read_file(out / "val.csv")), 120u);
  EXPECT_EQ(data_rows(read_file(out / "train.csv")), 1080u);
}

TEST(DataStatsIntegration, AuthorsFiles) {
  const fs::path coexp = testing::coexp_dir();
  auto r = testing::run_cohex("data stats --json " +
                              testing::shell_quote((coexp / "preprocessed/test.csv").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Json j = parse_json(r.output, "stats output");
  EXPECT_EQ(j["records"], 364);
  // The unseen task types are all in test: 28 + 26 + 26 pairs (make_splits.py's test-only list).
  EXPECT_EQ(j["tables"]["task_type"]["warm water"]["count"], 28);
  EXPECT_EQ(j["tables"]["task_type"]["make salad"]["count"], 26);
  EXPECT_EQ(j["tables"]["task_type"]["store egg"]["count"], 26);

  auto text = testing::run_cohex(
      "data stats " + testing::shell_quote((coexp / "CounterFactual_generated.json").string()));
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find(": 620 triplets\n"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("failure family"), std::string::npos) << text.output;
}

TEST(SplitCliHelp, SplitAndDataHaveHelp) {
  for (const char* cmd : {"split --help", "data --help", "data stats --help"}) {
    auto r = testing::run_cohex(cmd);
    EXPECT_EQ(r.exit_code, 0) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << cmd << "\n" << r.output;
  }
}

}  // namespace
}  // namespace cohex
