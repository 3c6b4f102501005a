// `cohex datagen` and `cohex data stats` as a user runs them: -q and the rejection counts,
// --episodes, --exclude-task-types, a bad config (exit 2), a count beyond what a plain config can
// make (exit 2 naming what fits, no file) and --allow-fewer. It runs the binary nine times, so it
// is an integration test (it was Generator.Cli among the unit tests).

#include <gtest/gtest.h>

#include <filesystem>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "data/dataset.h"
#include "tests/testing.h"

namespace cohex::generator {

using data::read_triplets_json;
using data::Triplet;
namespace {

std::string datagen_config(const std::string& name) {
  return (testing::source_dir() / "configs" / "datagen" / name).string();
}

TEST(GeneratorCli, WritesCountsAndRefusesAsDocumented) {
  auto dir = testing::make_temp_dir("datagen");
  std::string out = (dir / "cf.json").string();
  auto r = testing::run_cohex("-q datagen --config " +
                              testing::shell_quote(datagen_config("paper-cf.json")) +
                              " --count 30 --seed 4 --out " + testing::shell_quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_triplets_json(out).size(), 30u);
  // -q keeps the result line and drops the rejection counts (this run rejects one candidate,
  // which the run without -q below reports).
  EXPECT_NE(r.output.find("datagen: wrote 30 of 30 records"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("datagen: rejected"), std::string::npos) << r.output;
  auto loud = testing::run_cohex("datagen --config " +
                                 testing::shell_quote(datagen_config("paper-cf.json")) +
                                 " --count 30 --seed 4 --out " + testing::shell_quote(out));
  ASSERT_EQ(loud.exit_code, 0) << loud.output;
  EXPECT_NE(loud.output.find("datagen: rejected"), std::string::npos) << loud.output;
  std::string eps = (dir / "episodes.json").string();
  r = testing::run_cohex("-q datagen --episodes --config " +
                         testing::shell_quote(datagen_config("all-tasks.json")) +
                         " --count 12 --out " + testing::shell_quote(eps));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Json episodes = Json::parse(read_file(eps));
  ASSERT_EQ(episodes.size(), 12u);
  EXPECT_TRUE(episodes[0].contains("observations"));
  r = testing::run_cohex("data stats " + testing::shell_quote(out) + " --compare " +
                         testing::shell_quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("failure family (ref: cf.json)"), std::string::npos) << r.output;
  std::string bad = (dir / "bad.json").string();
  write_file_atomic(bad, R"({"count": "many"})");
  r = testing::run_cohex("datagen --config " + testing::shell_quote(bad) + " --out " +
                         testing::shell_quote((dir / "x.json").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("\"count\""), std::string::npos) << r.output;
  // --exclude-task-types adds to the config's exclusions.
  std::string seen = (dir / "seen.json").string();
  r = testing::run_cohex("-q datagen --config " +
                         testing::shell_quote(datagen_config("all-tasks.json")) +
                         " --count 40 --exclude-task-types 'make salad,warm water,store egg' "
                         "--out " +
                         testing::shell_quote(seen));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const Triplet& t : read_triplets_json(seen)) {
    for (const char* unseen : {"makeSalad", "warmWater", "storeEgg"}) {
      EXPECT_NE(t.task_id.rfind(unseen, 0), 0u) << t.task_id;
    }
  }
  // A count beyond what the config makes: exit 2 naming what fits, no file; --allow-fewer
  // writes what it made, with a warning.
  Json small = Json::parse(read_file(datagen_config("paper-cf.json")));
  small["tasks_dir"] = (testing::source_dir() / "configs" / "tasks").string();
  small["tasks"] = {"boil water"};
  small["max_attempts"] = 5;
  const std::string small_path = (dir / "small.json").string();
  write_file_atomic(small_path, small.dump(1));
  const std::string beyond = (dir / "beyond.json").string();
  r = testing::run_cohex("-q datagen --config " + testing::shell_quote(small_path) +
                         " --count 1500 --out " + testing::shell_quote(beyond));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cannot make 1500 distinct triplets"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fit: ask for at most that"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(beyond));
  // 1500 is beyond the config's space: refused before a draw (plain_space.h). Within the space,
  // one try per record makes the draws give up first, which the message tells apart.
  EXPECT_NE(r.output.find("distinct plan pairs exist"), std::string::npos) << r.output;
  Json one_try = small;
  one_try["max_attempts"] = 1;
  const std::string one_try_path = (dir / "one-try.json").string();
  write_file_atomic(one_try_path, one_try.dump(1));
  r = testing::run_cohex("-q datagen --config " + testing::shell_quote(one_try_path) +
                         " --count 900 --out " + testing::shell_quote(beyond));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("although its space holds"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fit what it made"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(beyond));
  r = testing::run_cohex("-q datagen --config " + testing::shell_quote(small_path) +
                         " --count 1500 --allow-fewer --out " + testing::shell_quote(beyond));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning"), std::string::npos) << r.output;
  const size_t written = read_triplets_json(beyond).size();
  EXPECT_GT(written, 0u);
  EXPECT_LT(written, 1500u);
}

}  // namespace
}  // namespace cohex::generator
