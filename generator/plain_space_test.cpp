// What the plain generator can make (plain_space.h): counts beyond the family totals
// are refused, and the exhaustive enumeration holds every injection a draw gives. (The
// generator's records against the enumeration: plain_space_integration_test.cpp.)

#include "generator/plain_space.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/paths.h"

namespace cohex::generator {
namespace {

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
}  // namespace cohex::generator
