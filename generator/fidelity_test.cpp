// Generator fidelity: skeletons and coverage against a reference, on
// hand-made records (the authors' file: fidelity_integration_test.cpp).

#include "generator/fidelity.h"

#include <gtest/gtest.h>

#include "data/dataset.h"
#include "tests/testing.h"

namespace cohex::generator {

namespace {

Triplet triplet(const std::string& id,
                const std::vector<std::string>& plan,
                const std::vector<std::string>& observation,
                const std::string& explanation) {
  Triplet t;
  t.task_id = id;
  t.plan_until_failure = plan;
  t.action = plan.back();
  t.observation = observation;
  t.explanation = explanation;
  t.label = "E";
  t.l_plan_exp = "N";
  t.l_obs_exp = "E";
  return t;
}

TEST(Fidelity, SkeletonsReplaceObjectsTasksAndActions) {
  std::vector<Triplet> none;
  SkeletonLexicon lex = skeleton_lexicon({&none});
  lex.tasks = {"boil water"};
  EXPECT_EQ(sentence_skeleton("Robot could not pick up pot because egg is blocking pot", lex),
            "Robot could not <act> <obj> because <obj> is blocking <obj>");
  EXPECT_EQ(sentence_skeleton("Failed to do (put_in, Mug, CoffeeMachine)", lex),
            "Failed to do (<act>, <obj>, <obj>)");
  EXPECT_EQ(sentence_skeleton("The robot failed to boil water because it dropped pot while "
                              "moving to fourth stove burner",
                              lex),
            "The robot failed to <task> because it dropped <obj> while <act> <obj>");
  EXPECT_EQ(
      sentence_skeleton("The robot failed to perform boil water because did not put_in pot", lex),
      "The robot failed to perform <task> because did not <act> <obj>");
  // A state word is no verb: "(open ...)" stays.
  EXPECT_EQ(sentence_skeleton("fridge (open)", lex), "<obj> (open)");
  EXPECT_EQ(sentence_skeleton("nothing is inside robot gripper", lex),
            "nothing is inside robot gripper");
  // Whole words only: "pan" is not replaced inside "panel".
  EXPECT_EQ(sentence_skeleton("panel is next to pan", lex), "panel is next to <obj>");
}

TEST(Fidelity, ObjectsOutsideTheCatalogueComeFromTheObservations) {
  std::vector<Triplet> data = {triplet("boilWater-a-autogen_dropped_e", {"move to pot"},
                                       {"sink on the right of side table"}, "dropped pot")};
  SkeletonLexicon lex = skeleton_lexicon({&data});
  EXPECT_EQ(sentence_skeleton("side table is blocking pot", lex), "<obj> is blocking <obj>");
  EXPECT_EQ(lex.tasks, std::vector<std::string>{"boil water"});
}

TEST(Fidelity, CoverageCountsPerFamily) {
  std::vector<Triplet> reference = {
      triplet("boilWater-a-autogen_dropped_e", {"move to pot", "pick up pot"},
              {"pot (empty)", "pot is on top of floor"}, "dropped pot while moving"),
      triplet("boilWater-b-autogen_dropped_e", {"move to pot"}, {"fridge (open)"},
              "pot was dropped by the robot."),
      triplet("boilWater-c-autogen_blocking_e", {"move to pot"}, {"pot (empty)"},
              "egg is blocking pot"),
  };
  // The same family with other objects: the first explanation's skeleton is generated, the
  // second's is not; "egg is blocking pot" is generated only under another family.
  std::vector<Triplet> generated = {
      triplet("heatPotato-x-autogen_dropped_e", {"move to plate", "pick up plate"},
              {"plate (empty)", "plate is on top of floor"}, "dropped plate while moving"),
      triplet("heatPotato-y-autogen_dropped_c", {"move to plate"}, {"plate (empty)"},
              "apple is blocking plate"),
  };
  FidelityReport r = compare_datasets(reference, generated, "ref.json", "gen.json");
  ASSERT_EQ(r.coverage.size(), 3u);  // blocking_e, dropped_e, all
  const FamilyCoverage& blocking = r.coverage[0];
  const FamilyCoverage& dropped = r.coverage[1];
  const FamilyCoverage& all = r.coverage[2];
  EXPECT_EQ(blocking.family, "blocking_e");
  EXPECT_EQ(blocking.explanations_covered, 0);
  EXPECT_EQ(dropped.family, "dropped_e");
  EXPECT_EQ(dropped.explanations, 2);
  EXPECT_EQ(dropped.explanations_covered, 1);
  EXPECT_EQ(dropped.plan_steps, 3);
  EXPECT_EQ(dropped.plan_steps_covered, 3);
  EXPECT_EQ(dropped.observations, 3);
  EXPECT_EQ(dropped.observations_covered, 2);  // "(open)" is never generated
  EXPECT_EQ(all.family, "all");
  EXPECT_EQ(all.explanations, 3);
  EXPECT_EQ(all.explanations_covered, 1);
  ASSERT_FALSE(r.uncovered.empty());
  EXPECT_NE(format_fidelity_text(r).find("dropped_e"), std::string::npos);
  EXPECT_NE(format_fidelity_json(r).find("\"explanations_share\": 0.5"), std::string::npos);
}

}  // namespace
}  // namespace cohex::generator
