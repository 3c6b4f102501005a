// data/unseen_tasks.h: which task types a test file's Table IV holds out, and the checks.

#include "data/unseen_tasks.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/pair_record.h"
#include "tests/testing.h"

namespace cohex::data {
namespace {
namespace fs = std::filesystem;

fs::path split_folder(const Json& info) {
  const fs::path dir = testing::make_temp_dir("unseen-split");
  write_file_atomic(dir / "test.csv",
                    "task_id\ttask_type\tpremise_type\tpremise\thypothesis\tlabel\n");
  if (!info.is_null()) write_file_atomic(dir / "run_info.json", info.dump());
  return dir;
}

Json split_info(const std::vector<std::string>& types) {
  return {{"command", "cohex split"}, {"config", {{"unseen_task_types", types}}}};
}

TEST(UnseenTaskTypes, ASplitFolderRecordsItsOwn) {
  const fs::path dir = split_folder(split_info({"water plant", "cook egg"}));
  const UnseenTaskTypes u =
      resolve_unseen_task_types((dir / "test.csv").string(), std::nullopt, "--unseen-task-types");
  EXPECT_EQ(u.types, (std::vector<std::string>{"water plant", "cook egg"}));
  EXPECT_EQ(u.source, (dir / "run_info.json").string());
  EXPECT_FALSE(u.paper);
  // The same types in another order agree; other types are refused, naming both.
  EXPECT_EQ(resolve_unseen_task_types((dir / "test.csv").string(),
                                      std::vector<std::string>{"cook egg", "water plant"}, "--x")
                .types.size(),
            2u);
  const std::string e = testing::user_error_of([&] {
    resolve_unseen_task_types((dir / "test.csv").string(), std::vector<std::string>{"make salad"},
                              "--unseen-task-types");
  });
  EXPECT_NE(e.find("--unseen-task-types \"make salad\" disagrees"), std::string::npos) << e;
  EXPECT_NE(e.find("\"water plant,cook egg\""), std::string::npos) << e;
}

TEST(UnseenTaskTypes, ExplicitSettingOtherwiseAndNoneWithoutOne) {
  // A run_info.json of another command (no unseen_task_types) is not a split's record.
  const fs::path dir = split_folder(Json{{"command", "cohex eval"}, {"config", Json::object()}});
  const std::string test = (dir / "test.csv").string();
  const UnseenTaskTypes set =
      resolve_unseen_task_types(test, std::vector<std::string>{"boil water"}, "data.x");
  EXPECT_EQ(set.types, std::vector<std::string>{"boil water"});
  EXPECT_EQ(set.source, "data.x");
  const UnseenTaskTypes none = resolve_unseen_task_types(test, std::nullopt, "data.x");
  EXPECT_TRUE(none.types.empty());
  EXPECT_NE(none.source.find("set data.x to score Table IV"), std::string::npos) << none.source;
  EXPECT_FALSE(is_authors_split_file(test));
}

TEST(UnseenTaskTypes, MalformedRecordIsAnErrorNamingTheFile) {
  const fs::path dir = split_folder(Json{{"config", {{"unseen_task_types", "make salad"}}}});
  const std::string e = testing::user_error_of(
      [&] { resolve_unseen_task_types((dir / "test.csv").string(), std::nullopt, "--x"); });
  EXPECT_NE(e.find((dir / "run_info.json").string() + ": config.unseen_task_types must be a list"),
            std::string::npos)
      << e;
}

TEST(UnseenTaskTypes, TrainingPairsOfAnUnseenTypeAreRefused) {
  PairRecord a, b;
  a.task_type = "boil water";
  b.task_type = "cook egg";
  EXPECT_NO_THROW(check_unseen_stay_unseen({a}, {"cook egg"}, "train.csv"));
  const std::string e = testing::user_error_of([&] {
    check_unseen_stay_unseen({a, b, b}, {"cook egg"}, "t.csv", "fix");
  });
  EXPECT_NE(e.find("t.csv: the training data holds 2 pair(s)"), std::string::npos) << e;
  EXPECT_NE(e.find("2 of \"cook egg\""), std::string::npos) << e;
  EXPECT_NE(e.find("(fix)"), std::string::npos) << e;
}

TEST(UnseenTaskTypes, CaptionNamesTheTypes) {
  EXPECT_EQ(unseen_caption({"water plant", "cook egg"}),
            "task types unseen in training (water plant, cook egg)");
  EXPECT_NE(unseen_caption({}).find("none"), std::string::npos);
}

}  // namespace
}  // namespace cohex::data
