// Generator fidelity (issue 15, item 3): skeletons, coverage against a reference, and the
// authors' explanation templates, which must give exactly the skeletons of the authors' file.

#include "datagen/fidelity.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "datagen/dataset.h"
#include "datagen/failures.h"
#include "datagen/generator.h"
#include "tests/testing.h"

namespace cohex::datagen {
namespace {

const std::vector<Triplet>& authors() {
  static const std::vector<Triplet> cf =
      read_triplets_json((testing::coexp_dir() / "CounterFactual_generated.json").string());
  return cf;
}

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

TEST(Fidelity, TheAuthorsFileCoversItself) {
  FidelityReport r = compare_datasets(authors(), authors(), "cf", "cf");
  const FamilyCoverage& all = r.coverage.back();
  EXPECT_EQ(all.explanations, 620);
  EXPECT_EQ(all.explanations_covered, 620);
  EXPECT_EQ(all.plan_steps_covered, all.plan_steps);
  EXPECT_EQ(all.observations_covered, all.observations);
}

TEST(Fidelity, CompareCommand) {
  const std::string cf = (testing::coexp_dir() / "CounterFactual_generated.json").string();
  auto r = testing::run_cohex("data compare --json --reference " + testing::shell_quote(cf) + " " +
                              testing::shell_quote(cf));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"explanations_share\": 1.0"), std::string::npos) << r.output;
  auto bad =
      testing::run_cohex("data compare --reference /no/such.json " + testing::shell_quote(cf));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("/no/such.json"), std::string::npos) << bad.output;
}

// A skeleton with every plan step ("<act> <obj>", "<act> <obj> on <obj>") as one slot: the
// template of a sentence, whatever kinds of action fill it.
std::string step_template(std::string s) {
  for (const char* prep : {" on <obj>", " in <obj>", " into <obj>"}) {
    for (size_t at; (at = s.find(std::string("<act> <obj>") + prep)) != std::string::npos;) {
      s.replace(at, 11 + std::string(prep).size(), "<act> <obj>");
    }
  }
  return s;
}

// explain_authors must speak the authors' language: every explanation it writes has the
// template of some explanation of the same family in their file (which kinds of action fill
// a missing or wrong-order template is the injection's business, measured by the fidelity
// report).
TEST(Fidelity, AuthorsTemplatesGiveTheAuthorsSkeletons) {
  GeneratorConfig c = read_generator_config(
      (testing::source_dir() / "configs" / "datagen" / "paper-cf.json").string());
  c.authors_phrasing_share = 1.0;
  c.count = 300;
  std::vector<TaskSpec> lib = read_generator_library(c);
  GenerationReport rep;
  std::vector<GeneratedRecord> records = generate(c, lib, nullptr, &rep);
  ASSERT_GT(records.size(), 200u);
  std::vector<Triplet> generated = triplets_of(records);
  SkeletonLexicon lex = skeleton_lexicon({&authors(), &generated});
  std::map<std::string, std::set<std::string>> theirs;
  for (const Triplet& t : authors()) {
    theirs[failure_family(t.task_id).value()].insert(
        step_template(sentence_skeleton(t.explanation, lex)));
  }
  std::map<std::string, int> authors_worded;
  for (const GeneratedRecord& r : records) {
    if (r.explanation_phrasing.find("/authors-") == std::string::npos) {
      // Only occupied receptacles fall back to cohex's wording (the authors have none).
      EXPECT_EQ(r.injection.claim.pred, Pred::kOccupied) << r.triplet.explanation;
      continue;
    }
    const std::string family = failure_family(r.triplet.task_id).value();
    ++authors_worded[family];
    EXPECT_TRUE(theirs[family].count(step_template(sentence_skeleton(r.triplet.explanation, lex))))
        << family << ": " << r.triplet.explanation;
  }
  EXPECT_GE(authors_worded.size(), 9u);
}

}  // namespace
}  // namespace cohex::datagen
