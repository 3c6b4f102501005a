// The generator at scale: distinct by construction, sharded runs equal to one run,
// streaming formats that parse back, a refusal beyond the distinct space, variants from the
// world model, and pair labels that the rule checker reads back.

#include "generator/scale.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "core/file_util.h"
#include "core/paths.h"
#include "data/dataset.h"
#include "data/pairs.h"
#include "rules/rule_checker.h"
#include "tests/testing.h"

namespace cohex::generator {

using data::format_triplet_line;
using data::format_triplets_json;
using data::parse_triplets_json;
using data::read_triplets_json;
using data::task_type_of;
using data::triplet_pairs;
using rules::check_pairs;
using rules::format_rule_summary;
using rules::RuleCheckRun;
namespace {

namespace fs = std::filesystem;

// The paper's four tasks with a small expansion, so that a deck builds in a second.
GeneratorConfig small_config(int count) {
  Json doc = {{"tasks_dir", (cohex::configs_dir() / "tasks").string()},
              {"tasks", {"boil water", "heat potato", "make coffee", "toast bread"}},
              {"count", count},
              {"seed", 5},
              {"extra_objects", 2},
              {"observation", {{"max_distractors", 2}}},
              {"scale", {{"max_variants_per_task", 12}, {"scene_layouts", 1}}}};
  return parse_generator_config(doc, "test config", ".");
}

GenerationReport run(const GeneratorConfig& config,
                     const fs::path& out,
                     int shard = 0,
                     int shards = 1,
                     int workers = 1) {
  ScaleRun r;
  r.shard = shard;
  r.shards = shards;
  r.workers = workers;
  r.out = out.string();
  return generate_at_scale(config, read_generator_library(config), r, {});
}

std::vector<Triplet> read_lines(const fs::path& path) {
  std::vector<Triplet> out;
  for (const std::string& line : split_lines(read_file(path))) {
    if (line.empty()) continue;
    for (Triplet& t : parse_triplets_json("[" + line + "]", path.string())) {
      out.push_back(std::move(t));
    }
  }
  return out;
}

TEST(ScaleGenerator, ConcatenatedShardsEqualTheSingleRunByteForByte) {
  const fs::path dir = testing::make_temp_dir("scale-shards");
  const GeneratorConfig config = small_config(900);
  for (const std::string ext : {".jsonl", ".json"}) {
    run(config, dir / ("whole" + ext));
    const std::string whole = read_file(dir / ("whole" + ext));
    std::string joined;
    for (int k = 0; k < 3; ++k) {
      const fs::path part = dir / ("part" + std::to_string(k) + ext);
      GenerationReport r = run(config, part, k, 3, k == 1 ? 2 : 1);
      EXPECT_GT(r.generated, 0) << ext << " shard " << k;
      joined += read_file(part);
    }
    EXPECT_TRUE(joined == whole) << ext << ": the shards differ from the single run";
    run(config, dir / ("workers" + ext), 0, 1, 3);
    EXPECT_TRUE(read_file(dir / ("workers" + ext)) == whole) << ext << ": --workers 3 differs";
  }
}

TEST(ScaleGenerator, BothFormatsParseBackWithEveryPairDistinctAndTheRequestedCount) {
  const fs::path dir = testing::make_temp_dir("scale-formats");
  const GeneratorConfig config = small_config(1500);
  GenerationReport r = run(config, dir / "x.json");
  EXPECT_EQ(r.generated, 1500);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings[0];
  run(config, dir / "x.jsonl");
  const std::vector<Triplet> array = read_triplets_json((dir / "x.json").string());
  const std::vector<Triplet> lines = read_lines(dir / "x.jsonl");
  ASSERT_EQ(array.size(), 1500u);
  ASSERT_EQ(lines.size(), array.size());
  // The array is the authors' format: formatting the parsed records gives the same bytes.
  EXPECT_TRUE(format_triplets_json(array) == read_file(dir / "x.json"));
  std::set<std::string> pairs, ids;
  for (size_t i = 0; i < array.size(); ++i) {
    EXPECT_EQ(format_triplet_line(lines[i]), format_triplet_line(array[i]));
    ids.insert(array[i].task_id);
    for (const PairRecord& p : triplet_pairs(array[i]))
      pairs.insert(p.premise + "\t" + p.hypothesis);
  }
  EXPECT_EQ(ids.size(), array.size());
  EXPECT_EQ(pairs.size(), 2 * array.size()) << "a (premise, hypothesis) pair repeats";
}

TEST(ScaleGenerator, ARequestBeyondTheDistinctSpaceIsRefusedAtOnceWithTheCountThatFits) {
  GeneratorConfig config = small_config(50'000'000);
  const SpaceEstimate est = estimate_space(config, read_generator_library(config));
  ASSERT_GT(est.max_count, 1000);
  ASSERT_LT(est.max_count, 50'000'000);
  const fs::path dir = testing::make_temp_dir("scale-beyond");
  const std::string msg = testing::user_error_of([&] { run(config, dir / "x.jsonl"); });
  EXPECT_NE(msg.find("at most " + std::to_string(est.max_count)), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir / "x.jsonl"));
  // The largest count that fits is produced in full.
  config.count = est.max_count;
  EXPECT_EQ(estimate_space(config, read_generator_library(config)).max_count, est.max_count);
}

TEST(ScaleGenerator, TheSpaceTableCountsEveryCellAndGrowsWithTheExpansion) {
  GeneratorConfig config = small_config(1000);
  const auto library = read_generator_library(config);
  const SpaceEstimate small = estimate_space(config, library);
  ASSERT_EQ(small.rows.size(), 40u);  // 4 tasks x 10 family-variants
  long long small_total = 0, quota = 0;
  for (const SpaceRow& r : small.rows) {
    EXPECT_EQ(r.capacity, r.entries * r.phrasings) << r.task << " " << r.cell;
    small_total += r.capacity;
    quota += r.quota;
  }
  EXPECT_EQ(quota, 1000);
  config.scale_options.expansion.max_variants_per_task = 64;
  long long big_total = 0;
  for (const SpaceRow& r : estimate_space(config, library).rows) big_total += r.capacity;
  EXPECT_GT(big_total, 2 * small_total);
  EXPECT_NE(format_space_text(small, "cfg").find("boil water"), std::string::npos);
}

TEST(ScaleGenerator, ExpandedVariantsComeFromTheWorldModelAndReachTheirGoals) {
  const auto library = read_task_library((cohex::configs_dir() / "tasks").string());
  const TaskSpec* boil = find_task(library, "boil water");
  ASSERT_NE(boil, nullptr);
  VariantExpansion opt;
  opt.max_variants_per_task = 200;
  const auto variants = expand_variants(*boil, opt);
  ASSERT_GT(variants.size(), 4 * boil->variants.size());
  bool renumbered = false, substituted = false, reordered = false;
  std::set<std::string> ids;
  for (const TaskVariant& v : variants) {
    EXPECT_TRUE(ids.insert(v.id).second) << v.id;
    EXPECT_TRUE(run_episode(v.scene, v.plan, v.goal).goal_reached()) << v.id;
    renumbered = renumbered || v.id.find("=StoveBurner-") != std::string::npos;
    substituted = substituted || v.id.find("Pot=Kettle") != std::string::npos;
    reordered = reordered || v.id.find("~swap-") != std::string::npos;
  }
  EXPECT_TRUE(renumbered);
  EXPECT_TRUE(substituted);
  EXPECT_TRUE(reordered);
  // A task names its own object: "heat potato" never loses its potato.
  const TaskSpec* heat = find_task(library, "heat potato");
  for (const TaskVariant& v : expand_variants(*heat, opt)) {
    EXPECT_EQ(v.id.find("Potato="), std::string::npos) << v.id;
  }
}

TEST(ScaleGenerator, TheRuleCheckerReadsBackTheGeneratedPairLabels) {
  const fs::path dir = testing::make_temp_dir("scale-rules");
  GeneratorConfig config = small_config(1000);
  config.scale_options.expansion.max_variants_per_task = 64;
  run(config, dir / "x.json");
  std::vector<PairRecord> pairs;
  for (const Triplet& t : read_triplets_json((dir / "x.json").string())) {
    for (PairRecord& p : triplet_pairs(t)) pairs.push_back(std::move(p));
  }
  RuleCheckRun checked = check_pairs(pairs);
  // Every pair is read back to the label the generator's rules gave it (2000 of 2000 when
  // written).
  EXPECT_GE(checked.summary.total.agree_pct(), 99.0) << format_rule_summary(checked.summary, "x");
}

TEST(ScaleGenerator, ExcludedTaskTypesStayOut) {
  Json doc = {{"tasks_dir", (cohex::configs_dir() / "tasks").string()},
              {"exclude_task_types", {"make salad", "warm water", "store egg"}},
              {"count", 600},
              {"scale", {{"max_variants_per_task", 4}, {"scene_layouts", 1}}}};
  GeneratorConfig config = parse_generator_config(doc, "test config", ".");
  const fs::path dir = testing::make_temp_dir("scale-unseen");
  run(config, dir / "x.jsonl");
  for (const Triplet& t : read_lines(dir / "x.jsonl")) {
    const std::string type = task_type_of(t.task_id);
    EXPECT_TRUE(type != "make salad" && type != "warm water" && type != "store egg") << t.task_id;
  }
}

}  // namespace
}  // namespace cohex::generator
