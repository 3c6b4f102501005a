// The rule checker on the authors' data: it reads at least 97%
// of the 1240 CounterFactual pairs and agrees with the authors' labels on at least 97% of them;
// RoboFail's free-text explanations come back unread, never guessed; `cohex rules` writes one
// prediction per row of a split file and exits 2 on bad input.

#include <gtest/gtest.h>

#include <filesystem>

#include "core/file_util.h"
#include "data/dataset.h"
#include "data/pairs.h"
#include "rules/rule_checker.h"
#include "tests/testing.h"

namespace cohex::rules {

using data::read_triplets_json;
using data::triplet_pairs;
namespace rule_checker_integration_tests {
namespace fs = std::filesystem;

TEST(RuleCheckerIntegration, AgreesWithTheAuthorsCounterFactualLabels) {
  std::vector<PairRecord> pairs;
  for (const auto& t :
       read_triplets_json((testing::coexp_dir() / "CounterFactual_generated.json").string())) {
    for (auto& p : triplet_pairs(t)) pairs.push_back(std::move(p));
  }
  ASSERT_EQ(pairs.size(), 1240u);
  RuleCheckRun run = check_pairs(pairs);
  const RuleTally& all = run.summary.total;
  EXPECT_GE(all.read_pct(), 97.0) << format_rule_summary(run.summary, "CF");
  EXPECT_GE(all.agree_pct(), 97.0) << format_rule_summary(run.summary, "CF");
  EXPECT_EQ(run.summary.families.size(), 10u);
}

TEST(RuleCheckerIntegration, RoboFailFreeTextIsUnreadAndTheCommandWritesEveryRow) {
  const fs::path test_csv = testing::coexp_dir() / "preprocessed" / "test.csv";
  const fs::path dir = testing::make_temp_dir("rules-it");
  auto r = testing::run_cohex("rules --data " + testing::shell_quote(test_csv.string()) +
                              " --out " + testing::shell_quote((dir / "p.jsonl").string()) +
                              " --report " + testing::shell_quote((dir / "r.json").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("robofail"), std::string::npos) << r.output;
  const std::string lines = read_file(dir / "p.jsonl");
  size_t rows = 0;
  for (char c : lines) rows += c == '\n';
  EXPECT_EQ(rows, 364u);
  Json report = Json::parse(read_file(dir / "r.json"));
  const Json& rf = report["families"]["robofail"];
  EXPECT_EQ(rf["pairs"], 111);
  // LLM explanations match no template: at most the few template-like ground truths are read
  // ("Dropped pot while moving"), and those agree.
  EXPECT_LE(rf["read"].get<int>(), 10);
  EXPECT_EQ(rf["agree"], rf["read"]);
  // Bad input: exit 2, the file named.
  const fs::path bad = dir / "bad.tsv";
  write_file_atomic(bad, "task_id\tlabel\nx\tE\n");
  auto b = testing::run_cohex("rules --data " + testing::shell_quote(bad.string()) + " --out " +
                              testing::shell_quote((dir / "q.jsonl").string()));
  EXPECT_EQ(b.exit_code, 2) << b.output;
  EXPECT_NE(b.output.find("bad.tsv"), std::string::npos) << b.output;
  EXPECT_FALSE(fs::exists(dir / "q.jsonl"));
}

}  // namespace rule_checker_integration_tests
}  // namespace cohex::rules
