// datagen writes only what explain accepts. 5,000 generated episodes of every
// task type and failure family go through the episode reader and the graphic's sub-graph at
// their failure step. (The explain examples of README.md and docs/ run as written in
// tests/readme_examples_integration_test.cpp, with every other documented command.)

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "explain/episode.h"
#include "explain/graphic.h"
#include "tests/testing.h"

namespace cohex::explain {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

TEST(DatagenWritesWhatExplainAccepts, FiveThousandGeneratedEpisodes) {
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

}  // namespace
}  // namespace cohex::explain
