// The pair templates and pair order of make_splits.py.

#include "data/pairs.h"

#include <gtest/gtest.h>

namespace cohex::data {
namespace {

Triplet make(const std::string& id, bool comment = true) {
  Triplet t;
  t.task_id = id;
  t.plan_until_failure = {"Move to mug", "Pick up Mug"};
  t.action = "pick up mug";
  t.observation = {"cup is inside robot gripper", "mug (filled with water and clean)"};
  t.explanation = "Wrong perception: glass and mug";
  t.label = "E";
  t.l_plan_exp = "N";
  t.l_obs_exp = "E";
  if (comment) t.comment = "annotated";
  return t;
}

TEST(TaskType, CamelCasePrefixToLowerWords) {
  EXPECT_EQ(task_type_of("boilWater-h5l377nj-autogen_dropped_e"), "boil water");
  EXPECT_EQ(task_type_of("warmWater-6_gt_step_59_gt_exp"), "warm water");
  EXPECT_EQ(task_type_of("switchDevices-2_x"), "switch devices");
  EXPECT_EQ(task_type_of("makeSalad"), "make salad");         // no '-': the whole id
  EXPECT_EQ(task_type_of("MakeCoffee-1"), "make coffee");     // leading capital
  EXPECT_EQ(task_type_of("makeTVStand-1"), "make tv stand");  // acronym run
}

TEST(Templates, ObservationPremise) {
  EXPECT_EQ(observation_premise(make("warmWater-6")),
            "Robot attempts to pick up mug. Robot sees cup is inside robot gripper, mug (filled "
            "with water and clean).");
}

TEST(Templates, PlanPremiseLowerCasesSteps) {
  EXPECT_EQ(plan_premise(make("warmWater-6")),
            "To warm water, robot has this plan - move to mug, pick up mug.");
}

TEST(Templates, ObservationThenPlanWithTheirLabels) {
  auto pairs = triplet_pairs(make("warmWater-6"));
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].premise_type, "observation");
  EXPECT_EQ(pairs[0].label, "E");  // L_obs_exp
  EXPECT_EQ(pairs[1].premise_type, "plan");
  EXPECT_EQ(pairs[1].label, "N");  // L_plan_exp
  for (const auto& p : pairs) {
    EXPECT_EQ(p.task_id, "warmWater-6");
    EXPECT_EQ(p.task_type, "warm water");
    EXPECT_EQ(p.hypothesis, "Wrong perception: glass and mug");
  }
}

TEST(BuildPairs, FiltersRoboFailAndKeepsOrder) {
  std::vector<Triplet> rf = {make("boilWater-1"), make("warmWater-2"),
                             make("cookEgg-3", /*comment=*/false), make("toastBread-4")};
  std::vector<Triplet> cf = {make("heatPotato-5", false), make("makeSalad-6", false)};
  PairSets sets = build_pairs(rf, cf);
  std::vector<std::string> pool_ids, test_ids;
  for (const auto& p : sets.pool) pool_ids.push_back(p.task_id + "/" + p.premise_type);
  for (const auto& p : sets.test_only) test_ids.push_back(p.task_id + "/" + p.premise_type);
  // RoboFail with comments first (cookEgg has none), then every counterfactual record — the
  // authors held out unseen task types from RoboFail only.
  EXPECT_EQ(pool_ids, (std::vector<std::string>{"boilWater-1/observation", "boilWater-1/plan",
                                                "toastBread-4/observation", "toastBread-4/plan",
                                                "heatPotato-5/observation", "heatPotato-5/plan",
                                                "makeSalad-6/observation", "makeSalad-6/plan"}));
  EXPECT_EQ(test_ids, (std::vector<std::string>{"warmWater-2/observation", "warmWater-2/plan"}));

  PairOptions options;
  options.unseen_task_types = {"boil water"};
  options.hold_out_unseen_counterfactuals = true;
  options.unseen_task_types.push_back("make salad");
  PairSets custom = build_pairs(rf, cf, options);
  ASSERT_EQ(custom.test_only.size(), 4u);
  EXPECT_EQ(custom.test_only[0].task_id, "boilWater-1");
  EXPECT_EQ(custom.test_only[2].task_id, "makeSalad-6");
  EXPECT_EQ(custom.pool.size(), 6u);
}

}  // namespace
}  // namespace cohex::data
