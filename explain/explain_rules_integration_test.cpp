// `cohex explain --all` scored against the ground truth of generated episodes, with and without
// the rule checker first, through the command line: the deberta-v3-tiny fixture answers
// "entailment" to almost every pair, so alone it accepts contradicted texts (critical errors);
// with --rules-first the rule checker reads the generated texts and none is accepted.

#include <gtest/gtest.h>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "tests/testing.h"

namespace cohex {
namespace {

namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

struct Explained {
  testing::CommandResult run;
  Json summary;
};

Explained explain_all(const fs::path& episodes, const std::string& name, const std::string& extra) {
  const fs::path out = testing::make_temp_dir("explain-rules-" + name) / "out";
  Explained e;
  e.run = run_cohex("explain --all --episode " + shell_quote(episodes.string()) + " --model " +
                    shell_quote((testing::fixtures_dir() / "deberta-v3-tiny").string()) +
                    " --out " + shell_quote(out.string()) + " " + extra);
  if (e.run.exit_code == 0) e.summary = read_json_file((out / "summary.json").string());
  return e;
}

// `count` episodes of the paper's configuration, with their ground truth.
fs::path generated_episodes(const std::string& name, int count, int seed) {
  const fs::path episodes = testing::make_temp_dir(name) / "episodes.json";
  auto gen =
      run_cohex("-q datagen --config " +
                shell_quote((testing::source_dir() / "configs/datagen/paper-cf.json").string()) +
                " --episodes --count " + std::to_string(count) + " --seed " + std::to_string(seed) +
                " --out " + shell_quote(episodes.string()));
  EXPECT_EQ(gen.exit_code, 0) << gen.output;
  return episodes;
}

TEST(ExplainRulesFirst, ScoredAgainstTheGroundTruthWithAndWithoutRules) {
  const fs::path episodes = generated_episodes("explain-rules-episodes", 20, 11);
  const Json doc = read_json_file(episodes.string());
  ASSERT_TRUE(doc[0].contains("expected")) << "datagen --episodes writes the ground truth";
  for (const auto& ep : doc) {
    const std::string t = ep["expected"]["template"].get<std::string>();
    EXPECT_TRUE(t == "E" || t == "N" || t == "C") << t;
  }

  const Explained alone = explain_all(episodes, "alone", "--min-margin 0");
  ASSERT_EQ(alone.run.exit_code, 0) << alone.run.output;
  const Json& a = alone.summary["score"]["total"];
  ASSERT_EQ(a["episodes"], 20);
  ASSERT_GT(a["texts_unsupported"].get<int>(), 0);
  EXPECT_GT(a["critical_errors"].get<int>(), 0) << "the fixture accepts contradicted texts";
  EXPECT_NE(alone.run.output.find("critical errors"), std::string::npos) << alone.run.output;
  EXPECT_FALSE(alone.summary["rules_first"].get<bool>());

  const Explained rules = explain_all(episodes, "rules", "--min-margin 0 --rules-first");
  ASSERT_EQ(rules.run.exit_code, 0) << rules.run.output;
  const Json& r = rules.summary["score"]["total"];
  EXPECT_EQ(r["critical_errors"], 0) << rules.summary["score"].dump(1);
  EXPECT_EQ(r["false_replacements"], 0) << rules.summary["score"].dump(1);
  // With the rules first, an episode ends without a coherent explanation only where the ground
  // truth supports neither its text nor the template.
  int not_coherent = 0;
  for (const auto& row : rules.summary["rows"]) {
    const std::string judged = row["judged"].get<std::string>();
    EXPECT_TRUE(judged == "right" || judged == "not presented as coherent") << row.dump();
    if (judged == "right") continue;
    ++not_coherent;
    const Json& truth = doc[row["index"].get<size_t>()]["expected"];
    EXPECT_NE(truth["text"], "E") << row.dump();
    EXPECT_NE(truth["template"], "E") << row.dump();
  }
  EXPECT_EQ(r["presented_coherent"].get<int>(), 20 - not_coherent);
  EXPECT_GE(r["presented_coherent"].get<int>(), 15) << rules.summary["score"].dump(1);
  EXPECT_TRUE(rules.summary["rules_first"].get<bool>());
  EXPECT_NE(rules.run.output.find("labelled by the rule checker"), std::string::npos)
      << rules.run.output;
  // Per family, task type and variant, and the rows say how each episode was judged.
  EXPECT_TRUE(rules.summary["score"]["families"].contains("dropped"));
  EXPECT_TRUE(rules.summary["score"]["variants"].contains("c"));
  EXPECT_EQ(rules.summary["rows"][0]["judged"], "right");

  const Explained bad = explain_all(episodes, "bad", "--free-text");
  EXPECT_EQ(bad.run.exit_code, 2);
  EXPECT_NE(bad.run.output.find("--free-text reads free text for --rules-first"), std::string::npos)
      << bad.run.output;
}

TEST(ExplainRulesFirst, EpisodesWithoutGroundTruthAreNotScored) {
  const fs::path episodes = generated_episodes("explain-rules-no-truth", 2, 5);
  Json doc = read_json_file(episodes.string());
  for (auto& ep : doc) {
    for (const char* key : {"expected", "label", "L_plan_exp", "L_obs_exp"}) ep.erase(key);
  }
  write_file_atomic(episodes, doc.dump());
  const Explained e = explain_all(episodes, "no-truth", "");
  ASSERT_EQ(e.run.exit_code, 0) << e.run.output;
  EXPECT_NE(e.run.output.find("no episode carries ground truth"), std::string::npos)
      << e.run.output;
  EXPECT_FALSE(e.summary["score"].contains("total"));
}

}  // namespace
}  // namespace cohex
