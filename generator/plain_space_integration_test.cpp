// The plain generator's records against its enumerated space (plain_space.h): every
// record it draws has one of its cell's plan pairs, so the bound holds; at the bound itself the
// draws make the count. Generation runs of a few seconds each, hence integration.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "core/paths.h"
#include "data/pairs.h"
#include "generator/plain_space.h"

namespace cohex::generator {

using data::pair_key_hash;
using data::plan_premise;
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
// run by hand; docs/generator.md's numbers were checked so).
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
    const uint64_t key = pair_key_hash(plan_premise(t) + "\t" + t.explanation);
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

}  // namespace
}  // namespace cohex::generator
