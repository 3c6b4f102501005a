// Counts of `cohex data stats`.

#include "data/stats.h"

#include <gtest/gtest.h>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "tests/testing.h"

namespace cohex::data {
namespace {

Triplet make(const std::string& id,
             const std::string& label,
             const std::string& plan,
             const std::string& obs,
             bool comment) {
  Triplet t;
  t.task_id = id;
  t.plan_until_failure = {"a"};
  t.action = "a";
  t.observation = {"b"};
  t.explanation = "e";
  t.label = label;
  t.l_plan_exp = plan;
  t.l_obs_exp = obs;
  if (comment) t.comment = "c";
  return t;
}

const CountTable& table(const DatasetStats& s, const std::string& name) {
  for (const auto& t : s.tables) {
    if (t.name == name) return t;
  }
  throw std::runtime_error("no table " + name);
}

std::vector<long long> row(const CountTable& t, const std::string& key) {
  for (const auto& [k, counts] : t.rows) {
    if (k == key) return counts;
  }
  return {};
}

TEST(FailureFamily, SuffixAfterAutogen) {
  EXPECT_EQ(failure_family("boilWater-h5l377nj-autogen_dropped_e").value_or(""), "dropped_e");
  EXPECT_EQ(failure_family("heatPotato-x-autogen_action-failed_c").value_or(""), "action-failed_c");
  EXPECT_FALSE(failure_family("warmWater-6_gt_step_59_gt_exp").has_value());
}

TEST(TripletStats, CountsLabelsPairsTasksAndFamilies) {
  std::vector<Triplet> ts = {make("boilWater-1-autogen_dropped_e", "E", "N", "E", false),
                             make("boilWater-2-autogen_dropped_c", "C", "N", "C", false),
                             make("warmWater-3", "E", "E", "N", true)};
  DatasetStats s = triplet_stats(ts, "mem.json");
  EXPECT_EQ(s.records, 3);
  EXPECT_EQ(s.kind, "triplets");
  EXPECT_EQ(row(table(s, "label"), "C"), (std::vector<long long>{1}));
  EXPECT_EQ(row(table(s, "label"), "E"), (std::vector<long long>{2}));
  EXPECT_EQ(row(table(s, "label"), "N"), (std::vector<long long>{0}));
  // {count, C, E, N} of the pair labels.
  EXPECT_EQ(row(table(s, "pair_label"), "observation"), (std::vector<long long>{3, 1, 1, 1}));
  EXPECT_EQ(row(table(s, "pair_label"), "plan"), (std::vector<long long>{3, 0, 1, 2}));
  EXPECT_EQ(row(table(s, "label_combination"), "E N E"), (std::vector<long long>{1}));
  EXPECT_EQ(row(table(s, "task_type"), "boil water"), (std::vector<long long>{2, 1, 1, 0}));
  EXPECT_EQ(row(table(s, "task_type"), "warm water"), (std::vector<long long>{1, 0, 1, 0}));
  EXPECT_EQ(row(table(s, "annotation"), "with comment"), (std::vector<long long>{1, 0, 1, 0}));
  EXPECT_EQ(row(table(s, "failure_family"), "dropped_c"), (std::vector<long long>{1, 1, 0, 0}));
  EXPECT_EQ(table(s, "failure_family").rows.size(), 2u);
}

TEST(StatsText, AlignedColumns) {
  std::vector<PairRecord> pairs = {{"boilWater-1", "boil water", "plan", "p", "h", "E"},
                                   {"boilWater-1", "boil water", "observation", "p", "h", "N"},
                                   {"switchDevices-2", "switch devices", "plan", "p", "h", "E"}};
  std::string text = format_stats_text(pair_stats(pairs, "train.csv"));
  EXPECT_EQ(text,
            "train.csv: 3 pairs\n"
            "\n"
            "label  count\n"
            "C          0\n"
            "E          2\n"
            "N          1\n"
            "\n"
            "task type       count  C  E  N\n"
            "boil water          2  0  1  1\n"
            "switch devices      1  0  1  0\n"
            "\n"
            "premise type  count  C  E  N\n"
            "observation       1  0  0  1\n"
            "plan              2  0  2  0\n");
}

TEST(StatsJson, MachineReadable) {
  std::vector<PairRecord> pairs = {{"a-1-autogen_missing_e", "a", "plan", "p", "h", "C"}};
  Json j = Json::parse(format_stats_json(pair_stats(pairs, "x.csv")));
  EXPECT_EQ(j["records"], 1);
  EXPECT_EQ(j["kind"], "pairs");
  EXPECT_EQ(j["tables"]["label"]["C"], 1);
  EXPECT_EQ(j["tables"]["premise_type"]["plan"]["C"], 1);
  EXPECT_EQ(j["tables"]["failure_family"]["missing_e"]["count"], 1);
}

TEST(FileStats, SniffsJsonAndTsv) {
  auto dir = testing::make_temp_dir("stats");
  std::string tsv = (dir / "train.csv").string();
  write_pairs_tsv(tsv, {{"a-1", "a", "plan", "p", "h", "N"}});
  EXPECT_EQ(file_stats(tsv).kind, "pairs");
  std::string json = (dir / "d.txt").string();
  write_file_atomic(json,
                    "\n [{\"task_id\": \"a-1\", \"plan_until_failure\": [\"x\"], "
                    "\"action\": \"x\", \"observation\": [\"y\"], \"explanation\": \"z\", "
                    "\"label\": \"N\", \"L_plan_exp\": \"N\", \"L_obs_exp\": \"N\"}]");
  DatasetStats s = file_stats(json);
  EXPECT_EQ(s.kind, "triplets");
  EXPECT_EQ(s.records, 1);
}

}  // namespace
}  // namespace cohex::data
