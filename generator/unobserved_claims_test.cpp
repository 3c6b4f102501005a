// missing_c records whose observation shows nothing of the claim (unobserved_claims.h): their
// observation pair is N and the record stays C (the plan pair), as in the authors' train.csv;
// the rule checker reads every such pair back to its label; without the key nothing changes.

#include "generator/unobserved_claims.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/paths.h"
#include "data/pairs.h"
#include "generator/generator.h"
#include "rules/rule_checker.h"

namespace cohex::generator {

using data::triplet_pairs;
using rules::check_pairs;
using rules::RuleCheckRun;
namespace {

GeneratorConfig unobserved_config(int count) {
  GeneratorConfig config = read_generator_config(
      (configs_dir() / "ablations/generator-fidelity/paper-cf-authors-80-unobserved.json")
          .string());
  config.count = count;
  return config;
}

TEST(UnobservedClaims, TwoThirdsOfMissingCObservationPairsAreNAndReadBack) {
  GeneratorConfig config = unobserved_config(620);
  EXPECT_DOUBLE_EQ(config.missing_c_unobserved_share, 0.66);
  const std::vector<TaskSpec> library = read_generator_library(config);
  GenerationReport report;
  int missing_c = 0, unobserved = 0;
  std::vector<PairRecord> pairs;
  for (const GeneratedRecord& r : generate(config, library, nullptr, &report)) {
    if (r.injection.family != Family::kMissing || !r.injection.contradicting) continue;
    ++missing_c;
    EXPECT_EQ(r.triplet.label, "C");
    EXPECT_EQ(r.triplet.l_plan_exp, "C");
    if (r.triplet.l_obs_exp == "N") {
      ++unobserved;
      EXPECT_FALSE(r.triplet.observation.empty()) << r.triplet.task_id;
    } else {
      EXPECT_EQ(r.triplet.l_obs_exp, "C");
    }
    for (auto& p : triplet_pairs(r.triplet)) pairs.push_back(std::move(p));
  }
  ASSERT_EQ(missing_c, 44);  // the authors' balance at 620
  // 0.66 drawn, minus the records whose every sentence shows the evidence (kept as C).
  EXPECT_GE(unobserved, 20);
  EXPECT_LE(unobserved, 32);
  const RuleCheckRun run = check_pairs(pairs);
  EXPECT_EQ(run.summary.total.read, static_cast<int>(pairs.size()));
  EXPECT_EQ(run.summary.total.agree, static_cast<int>(pairs.size()));
}

TEST(UnobservedClaims, AnItemThatShowsTheEvidenceIsLeftOut) {
  GeneratorConfig config = unobserved_config(620);
  const std::vector<TaskSpec> library = read_generator_library(config);
  config.missing_c_unobserved_share = 0;
  GenerationReport report;
  int checked = 0;
  for (const GeneratedRecord& r : generate(config, library, nullptr, &report)) {
    if (r.injection.family != Family::kMissing || !r.injection.contradicting) continue;
    // Without the key every missing_c observation shows the evidence (C) ...
    EXPECT_EQ(r.triplet.l_obs_exp, "C");
    // ... and what is left without it observes nothing of the claim.
    const std::vector<ObservationItem> left = unobserved_claim_items(r.injection, r.observation);
    EXPECT_LT(left.size(), r.observation.size());
    if (!left.empty()) {
      const int i = r.injection.explained_step;
      EXPECT_EQ(label_record(r.injection.episode, i, left, {r.injection.claim}).second.label,
                Coherence::kN);
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

TEST(UnobservedClaims, TheShareMustBeAProbability) {
  Json doc = {{"missing_c_unobserved_share", 1.5}};
  EXPECT_THROW(parse_generator_config(doc, "test config", "."), UserError);
}

}  // namespace
}  // namespace cohex::generator
