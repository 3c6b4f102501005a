// What the plain generator can make (issue 26, plain_space.h): every record it draws has one of
// the enumerated plan pairs of its cell, so the bound holds, and counts beyond the bound are
// refused before a draw.

#include "datagen/plain_space.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "core/paths.h"
#include "datagen/pairs.h"

namespace cohex::datagen {
namespace {

// The cell of a record, in plain_space's layout.
size_t record_cell(const PlainSpace& space, const GeneratedRecord& r) {
  const auto it = std::find(space.tasks.begin(), space.tasks.end(), r.task->name);
  EXPECT_NE(it, space.tasks.end()) << r.task->name;
  const size_t family =
      static_cast<size_t>(std::find(kAllFamilies.begin(), kAllFamilies.end(), r.injection.family) -
                          kAllFamilies.begin());
  return 10 * static_cast<size_t>(it - space.tasks.begin()) + 2 * family +
         (r.injection.contradicting ? 1 : 0);
}

// Generates `count` records of a shipped config (fewer allowed) and checks that each plan pair
// is one of its cell's enumerated keys. COHEX_PLAIN_SPACE_COUNT raises the count (a long check,
// run by hand; the README's numbers were checked so).
void expect_records_within_space(const std::string& config_file, int count) {
  GeneratorConfig config = read_generator_config((configs_dir() / config_file).string());
  if (const char* n = std::getenv("COHEX_PLAIN_SPACE_COUNT")) count = std::atoi(n);
  config.count = count;
  config.allow_fewer = true;
  const std::vector<TaskSpec> library = read_generator_library(config);
  const PlainSpace space = plain_space(config, library);
  GenerationReport report;
  const std::vector<GeneratedRecord> records = generate(config, library, nullptr, &report);
  ASSERT_GT(records.size(), 0u);
  size_t outside = 0;
  for (const GeneratedRecord& r : records) {
    Triplet t = r.triplet;
    t.task_id.clear();  // generate() keys a record before it has its id
    const uint64_t key = plan_pair_hash(plan_premise(t) + "\t" + t.explanation);
    const auto& keys = space.cell_keys[record_cell(space, r)];
    if (!std::binary_search(keys.begin(), keys.end(), key)) {
      if (++outside <= 3)
        ADD_FAILURE() << config_file << ": not enumerated: " << r.triplet.task_id << " ("
                      << r.explanation_phrasing << "): " << t.explanation;
    }
  }
  EXPECT_EQ(outside, 0u) << config_file << ": " << records.size() << " records";
}

TEST(PlainSpace, EveryGeneratedPlanPairIsEnumerated) {
  expect_records_within_space("datagen/paper-cf.json", 1000);
  expect_records_within_space("datagen/all-tasks.json", 1000);
  // Background states and the authors' templates.
  expect_records_within_space("ablations/generator-fidelity/seen-plus-new-authors-80.json", 1000);
}

TEST(PlainSpace, ACountBeyondTheFamilyTotalsIsRefusedAndTheLargestFittingOneIsNot) {
  GeneratorConfig config =
      read_generator_config((configs_dir() / "datagen/paper-cf.json").string());
  const PlainSpace space = plain_space(config, read_generator_library(config));
  ASSERT_GT(space.max_count, 620);  // the config's own count fits
  EXPECT_EQ(plain_shortfall(space, config.count), "");
  EXPECT_EQ(plain_shortfall(space, space.max_count), "");
  const std::string beyond = plain_shortfall(space, space.max_count + 1);
  EXPECT_NE(beyond.find("distinct plan pairs exist"), std::string::npos) << beyond;
  EXPECT_NE(plain_shortfall(space, 6200), "");
  // Hand check of the family totals: _e and _c share a family's plan pairs, so the union is at
  // least each column and at most their sum.
  for (size_t f = 0; f < 5; ++f) {
    EXPECT_GE(space.family_capacity[f], space.column_capacity[2 * f]);
    EXPECT_GE(space.family_capacity[f], space.column_capacity[2 * f + 1]);
    EXPECT_LE(space.family_capacity[f],
              space.column_capacity[2 * f] + space.column_capacity[2 * f + 1]);
  }
}

TEST(PlainSpace, AtAShareOfOneOnlyTheAuthorsTemplatesCountAndTheBoundIsMade) {
  // Every explanation in the authors' templates: cohex's phrasings only where none fits, so the
  // dropped family (two templates) bounds the count far below paper-cf's.
  GeneratorConfig config = read_generator_config(
      (configs_dir() / "ablations/generator-fidelity/paper-cf-authors-100.json").string());
  const std::vector<TaskSpec> library = read_generator_library(config);
  const PlainSpace space = plain_space(config, library);
  EXPECT_LT(space.max_count, 620);
  EXPECT_NE(plain_shortfall(space, 620).find("dropped"), std::string::npos);
  config.count = space.max_count;
  GenerationReport report;
  EXPECT_EQ(generate(config, library, nullptr, &report).size(),
            static_cast<size_t>(space.max_count));
}

TEST(PlainSpace, EnumeratingEveryRandomChoiceFindsAtLeastWhatOneDrawFinds) {
  GeneratorConfig config =
      read_generator_config((configs_dir() / "datagen/paper-cf.json").string());
  const std::vector<TaskSpec> library = read_generator_library(config);
  const TaskSpec& task = library.front();
  const TaskVariant& v = task.variants.front();
  for (Family f : kAllFamilies) {
    for (bool c : {false, true}) {
      const auto all = enumerate_all_injections(v.scene, v.plan, v.goal, f, c, config.injection);
      for (uint64_t seed : {1u, 2u, 3u}) {
        Rng rng(seed);
        const auto drawn =
            enumerate_injections(v.scene, v.plan, v.goal, f, c, config.injection, &rng);
        EXPECT_GE(all.size(), drawn.size()) << family_name(f) << (c ? "_c" : "_e");
        for (const Injection& d : drawn) {
          const bool found = std::any_of(all.begin(), all.end(), [&](const Injection& a) {
            return a.claim.to_string() == d.claim.to_string() &&
                   a.explained_step == d.explained_step && a.plan == d.plan;
          });
          EXPECT_TRUE(found) << family_name(f) << (c ? "_c" : "_e") << " " << d.claim.to_string();
        }
      }
    }
  }
}

}  // namespace
}  // namespace cohex::datagen
