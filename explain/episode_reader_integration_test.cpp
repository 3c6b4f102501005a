// Issue 22, item 2: datagen writes only what explain accepts. 5,000 generated episodes of every
// task type and failure family go through the episode reader and the graphic's sub-graph at
// their failure step; and the README's explain example runs exactly as written.

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "explain/episode.h"
#include "explain/graphic.h"
#include "tests/command.h"
#include "tests/testing.h"

namespace cohex::explain {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

TEST(EpisodeReader, FiveThousandGeneratedEpisodesAreAccepted) {
  const fs::path dir = testing::make_temp_dir("episodes-5000");
  const std::string config = (testing::source_dir() / "configs/datagen/all-tasks.json").string();
  std::set<std::string> task_types;
  std::map<std::string, int> families;
  int read = 0;
  // Five files of 1,000 (five seeds) rather than one of 5,000: the same coverage, a fifth of the
  // memory for the parsed JSON.
  for (int seed = 1; seed <= 5; ++seed) {
    const fs::path file = dir / ("episodes-" + std::to_string(seed) + ".json");
    auto r = run_cohex("-q datagen --config " + shell_quote(config) +
                       " --episodes --count 1000 --seed " + std::to_string(seed) + " --out " +
                       shell_quote(file.string()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Json doc = read_json_file(file.string());
    ASSERT_TRUE(doc.is_array());
    ASSERT_EQ(doc.size(), 1000u);
    for (size_t i = 0; i < doc.size(); ++i) {
      const std::string where = file.string() + ": episode " + std::to_string(i);
      Episode ep;
      try {
        ep = parse_episode(doc[i], where);
        observation_subgraph(ep, ep.failure_step);
        plan_premise(ep, ep.failure_step);
      } catch (const std::exception& e) {
        ADD_FAILURE() << e.what();
        continue;
      }
      task_types.insert(ep.task_type);
      ++families[ep.failure_type + "_" + ep.variant];
      ++read;
    }
    fs::remove(file);
  }
  EXPECT_EQ(read, 5000);
  EXPECT_EQ(task_types.size(), 10u);  // all-tasks.json: RoboFail's ten task types
  for (const char* family : {"wrong_order", "dropped", "blocking", "action-failed", "missing"}) {
    for (const char* variant : {"c", "e"}) {
      const std::string key = std::string(family) + "_" + variant;
      EXPECT_GT(families[key], 0) << key;
    }
  }
}

TEST(EpisodeReader, ReadmeExplainExampleRunsAsWritten) {
  // README "Explaining a failure": the two commands, from a fresh folder, with the tiny
  // DeBERTa-v3 fixture as DIR (its labels are NLI names).
  const fs::path cwd = testing::make_temp_dir("readme-explain");
  const std::string source = testing::source_dir().string();
  const std::string model = (testing::fixtures_dir() / "deberta-v3-tiny").string();
  const std::string readme = read_file(testing::source_dir() / "README.md");
  const std::string gen =
      "build/cohex datagen --config configs/datagen/paper-cf.json --episodes --count 20 --out "
      "episodes.json";
  const std::string explain =
      "build/cohex explain --episode episodes.json --index 3 --model DIR --out explained/";
  ASSERT_NE(readme.find(gen), std::string::npos) << "the README's example changed";
  ASSERT_NE(readme.find(explain), std::string::npos) << "the README's example changed";
  // build/cohex and configs/ as the README's reader has them: links in the fresh folder.
  fs::create_directories(cwd / "build");
  fs::create_symlink(COHEX_BINARY, cwd / "build" / "cohex");
  fs::create_symlink(fs::path(source) / "configs", cwd / "configs");
  std::string with_model = explain;
  with_model.replace(with_model.find("DIR"), 3, shell_quote(model));
  for (const std::string& command : {gen, with_model}) {
    SCOPED_TRACE(command);
    auto c = testing::run_command("cd " + shell_quote(cwd.string()) + " && " + command);
    ASSERT_EQ(c.exit_code, 0) << c.output;
  }
  EXPECT_TRUE(fs::exists(cwd / "explained" / "explanation.json"));
  EXPECT_TRUE(fs::exists(cwd / "explained" / "explanation.html"));
}

}  // namespace
}  // namespace cohex::explain
