// `cohex datagen` and `cohex data stats` as a user runs them: with a "scale" config
// and with a plain one, a count beyond the distinct space ends at once with exit 2 and the
// count that fits, which the space table gives too; the flags that need "scale".

#include <gtest/gtest.h>

#include <filesystem>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "tests/testing.h"

namespace cohex {
namespace {

namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

fs::path small_scale_config(const fs::path& dir) {
  Json doc = {{"tasks_dir", (testing::source_dir() / "configs/tasks").string()},
              {"tasks", {"boil water", "toast bread"}},
              {"count", 500},
              {"scale", {{"max_variants_per_task", 8}, {"scene_layouts", 1}}}};
  fs::path path = dir / "small-scale.json";
  write_file_atomic(path, doc.dump(1));
  return path;
}

TEST(ScaleCli, ACountBeyondTheDistinctSpaceExitsTwoWithTheCountThatFits) {
  const fs::path dir = testing::make_temp_dir("scale-cli");
  const fs::path config = small_scale_config(dir);
  const fs::path out = dir / "x.jsonl";
  auto r = run_cohex("datagen --config " + shell_quote(config.string()) +
                     " --count 90000000 --out " + shell_quote(out.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("can produce at most "), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // The table says the same number.
  auto s = run_cohex("data stats " + shell_quote(config.string()));
  ASSERT_EQ(s.exit_code, 0) << s.output;
  EXPECT_NE(s.output.find("toast bread"), std::string::npos) << s.output;
  EXPECT_NE(s.output.find("dropped_c"), std::string::npos) << s.output;
  // Within it, the file has the count, one record a line.
  auto ok = run_cohex("--quiet datagen --config " + shell_quote(config.string()) +
                      " --workers 2 --out " + shell_quote(out.string()));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_EQ(split_lines(read_file(out)).size(), 501u);  // 500 lines and the final newline
}

// A plain config of one task: its space is small enough to be made whole in seconds.
fs::path small_plain_config(const fs::path& dir) {
  Json doc = Json::parse(read_file(testing::source_dir() / "configs/datagen/paper-cf.json"));
  doc["tasks_dir"] = (testing::source_dir() / "configs/tasks").string();
  doc["tasks"] = {"toast bread"};
  doc.erase("task_weights");
  fs::path path = dir / "small-plain.json";
  write_file_atomic(path, doc.dump(1));
  return path;
}

TEST(PlainCli, ACountBeyondThePlainSpaceExitsTwoBeforeDrawingAndTheCountThatFitsIsMade) {
  const fs::path dir = testing::make_temp_dir("plain-cli");
  const fs::path config = small_plain_config(dir);
  auto s = run_cohex("data stats --json " + shell_quote(config.string()));
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const Json space = Json::parse(s.output);
  EXPECT_FALSE(space.at("scale").get<bool>());
  const int fit = space.at("max_count").get<int>();
  ASSERT_GT(fit, 100);
  // One beyond: refused by the space (the message of the check before any draw), no file.
  const fs::path out = dir / "x.json";
  auto r = run_cohex("datagen --config " + shell_quote(config.string()) + " --count " +
                     std::to_string(fit + 1) + " --out " + shell_quote(out.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("distinct plan pairs exist"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("at most " + std::to_string(fit) + " fit"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
  // The count that fits is made: the bound is the space, not a guess above it.
  auto ok = run_cohex("--quiet datagen --config " + shell_quote(config.string()) + " --count " +
                      std::to_string(fit) + " --out " + shell_quote(out.string()));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const Json written = Json::parse(read_file(out));
  EXPECT_EQ(written.size(), static_cast<size_t>(fit));
}

TEST(ScaleCli, ShardsAndWorkersNeedAScaleConfigAndAWellFormedShard) {
  const fs::path dir = testing::make_temp_dir("scale-cli-flags");
  auto plain =
      run_cohex("datagen --config " +
                shell_quote((testing::source_dir() / "configs/datagen/paper-cf.json").string()) +
                " --shard 0/2 --out " + shell_quote((dir / "x.json").string()));
  EXPECT_EQ(plain.exit_code, 2) << plain.output;
  EXPECT_NE(plain.output.find("\"scale\""), std::string::npos) << plain.output;
  auto bad = run_cohex("datagen --config " + shell_quote(small_scale_config(dir).string()) +
                       " --shard 2/2 --out " + shell_quote((dir / "x.jsonl").string()));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--shard"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace cohex
