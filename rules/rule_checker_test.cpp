// The rule checker: hand-written pairs of every family in the authors' templates and in cohex's
// phrasings get the paper's labels; unreadable text gets no label and a reason; pairs the
// generator writes read back to the labels it gave them; the command's files.

#include "rules/rule_checker.h"

#include <gtest/gtest.h>

#include "core/file_util.h"
#include "data/dataset.h"
#include "data/pairs.h"
#include "generator/generator.h"
#include "tests/testing.h"

namespace cohex::rules {

using data::Triplet;
using generator::GenerationReport;
using generator::GeneratorConfig;
using generator::TaskSpec;
using generator::generate;
using generator::read_generator_config;
using generator::read_task_library;
using generator::triplets_of;

using data::triplet_pairs;
using data::write_triplets_json;
namespace rule_checker_tests {

std::string obs(const std::string& action, const std::string& sentences) {
  return "Robot attempts to " + action + ". Robot sees " + sentences + ".";
}

std::string plan(const std::string& steps) {
  return "To boil water, robot has this plan - " + steps + ".";
}

// The rule label of a pair, or "unread".
std::string label(const std::string& premise_type,
                  const std::string& premise,
                  const std::string& hypothesis,
                  const RuleCheckOptions& options = {}) {
  PairRecord p{"boilWater-x-autogen_test", "boil water", premise_type, premise, hypothesis, "N"};
  RuleCheck r = check_pair(p, options);
  return r.label ? to_string(*r.label) : "unread";
}

struct Case {
  const char* premise_type;
  std::string premise;
  const char* hypothesis;
  const char* want;
};

void expect_all(const std::vector<Case>& cases) {
  for (const auto& c : cases) {
    EXPECT_EQ(label(c.premise_type, c.premise, c.hypothesis), c.want)
        << c.premise << " | " << c.hypothesis;
  }
}

// Records of CounterFactual_generated.json, one per family and template, with their labels.
TEST(RuleChecker, TheAuthorsTemplates) {
  const std::string wo_plan =
      plan("move to coffee machine, turn on coffee machine, put mug in coffee machine");
  expect_all({
      // wrong_order: the plan decides, the observation is neutral.
      {"plan", wo_plan, "Wrong plan - put mug in coffee machine after turn on coffee machine", "E"},
      {"plan", wo_plan,
       "The robot fails because it put mug in coffee machine before doing - turn on coffee "
       "machine",
       "C"},
      {"observation",
       obs("put mug in coffee machine",
           "faucet (turned off), mug is inside coffee "
           "machine"),
       "Wrong plan - put mug in coffee machine after turn on coffee machine", "N"},
      // dropped: an empty gripper while moving entails it, the object in the gripper refutes.
      {"observation", obs("move to sink", "nothing is inside robot gripper, sink beside bed"),
       "Robot failed to keep pot in the gripper while moving to sink.", "E"},
      {"observation", obs("move to sink", "pot is inside robot gripper, pot is on top of floor"),
       "dropped pot while moving", "C"},
      {"plan", plan("move to pot, pick up pot, move to sink"), "pot was dropped by the robot.",
       "N"},
      // blocking: B on the target entails it; the target on B refutes it.
      {"observation",
       obs("pick up pot", "nothing is inside robot gripper, fridge (closed), pot is below fridge"),
       "pot is being blocked by fridge", "E"},
      {"observation",
       obs("pick up pot",
           "fridge (closed), nothing is inside robot gripper, pot is on top of "
           "fridge"),
       "pot is being blocked by fridge", "C"},
      // The authors keep the blocker's old place next to the new one: E all the same.
      {"observation",
       obs("pick up mug",
           "egg is on top of first countertop, nothing is inside robot gripper, "
           "egg is on top of mug"),
       "The robot failed to perform (pick_up, Mug) because egg is blocking mug", "E"},
      // Furniture on a plate blocks it; what the plate carries does not.
      {"observation",
       obs("pick up plate", "nothing is inside robot gripper, plate is below fridge"),
       "fridge is blocking plate", "E"},
      {"observation", obs("pick up plate", "nothing is inside robot gripper, plate is below egg"),
       "egg is blocking plate", "N"},
      // action-failed: a fact that denies the effect entails it, the effect refutes it.
      {"observation", obs("pick up mug", "nothing is inside robot gripper, mug is above Cup"),
       "Failed to do (pick_up, Mug)", "E"},
      {"observation", obs("pick up mug", "mug is inside robot gripper"),
       "The robot failed to complete make coffee because it failed to execute (pick_up, Mug)", "C"},
      {"observation",
       obs("turn off faucet",
           "mug is on top of first countertop, faucet (turned "
           "on)"),
       "The robot failed to perform boil water because it failed to execute (toggle_off, "
       "Faucet).",
       "E"},
      {"observation",
       obs("put pot in sink",
           "nothing is inside robot gripper, pot is on top of "
           "cabinet"),
       "The robot failed to perform boil water because did not put_in pot", "E"},
      {"observation", obs("put pot in sink", "fridge (open), pot is inside sink"),
       "The robot failed to perform boil water because did not put_in pot", "C"},
      {"observation", obs("pour mug into sink", "fridge (closed), sink (filled with liquid)"),
       "The robot failed to perform make coffee because did not pour mug", "C"},
      {"observation", obs("pour mug into sink", "fridge (closed), sink (empty)"),
       "Failed to do (pour, Mug, Sink)", "E"},
      {"plan", plan("move to mug, pick up mug"), "Failed to do (pick_up, Mug)", "N"},
      // missing: the plan decides (the step is there or not), and so may the gripper.
      {"plan",
       plan("move to pot, pick up pot, move to sink, put pot in sink, turn on faucet, turn off "
            "faucet, move to stove burner, put pot on fourth stove burner"),
       "Robot failed to execute - pick up pot) because it did not do put pot on fourth stove "
       "burner before executing it.",
       "E"},
      {"plan",
       plan("move to pot, pick up pot, move to sink, put pot in sink, turn on faucet, turn off "
            "faucet, pick up pot, move to stove burner, put pot on fourth stove burner"),
       "The robot can't put pot on fourth stove burner without doing pick up pot before.", "C"},
      {"observation",
       obs("put pot on fourth stove burner",
           "nothing is inside robot gripper, "
           "fourth stove burner is beside ladle"),
       "The robot failed because the step of pick up pot is missing before put pot on fourth "
       "stove burner",
       "E"},
      {"observation",
       obs("put pot on fourth stove burner",
           "nothing is inside robot gripper, pot is inside robot gripper"),
       "The robot failed because there is no pick up pot action in the plan before put pot on "
       "fourth stove burner.",
       "C"},
      {"observation",
       obs("put pot on fourth stove burner", "fourth stove burner is on the right of newspaper"),
       "The robot failed because there is no pick up pot action in the plan before put pot on "
       "fourth stove burner.",
       "N"},
  });
}

// cohex's own phrasings (explanations.cpp) over premises as pairs.cpp and episode.cpp render
// them.
TEST(RuleChecker, CohexPhrasings) {
  expect_all({
      {"plan", plan("move to pot, pick up pot, put pot on stove burner"),
       "The robot failed to boil water because the robot did put pot on stove burner before "
       "pick up pot.",
       "C"},
      {"plan", plan("move to pot, put pot on stove burner"),
       "Failure: picking up pot came before putting pot on stove burner in its plan.", "C"},
      {"plan", plan("move to pot, put pot on stove burner"),
       "It tried to put pot on stove burner before it had done pick up pot.", "E"},
      {"observation",
       obs("move to sink", "nothing is inside robot gripper, pot is on top of floor, sink"),
       "Boil water failed because the robot dropped pot on its way to sink", "E"},
      {"observation", obs("move to sink", "pot is inside robot gripper, sink"),
       "The robot lost its grip on pot before reaching sink.", "C"},
      {"observation", obs("pick up pot", "nothing is inside robot gripper, egg is on top of pot"),
       "The robot could not boil water: egg blocked pot, so the robot could not grasp it", "E"},
      {"observation",
       obs("pick up pot",
           "nothing is inside robot gripper, egg is on the left of "
           "pot"),
       "Egg was in the way of pot.", "C"},
      {"observation",
       obs("put pot on stove burner",
           "pot is inside robot gripper, kettle is on "
           "top of first stove burner"),
       "The robot failed to complete boil water because kettle was already occupying first "
       "stove burner",
       "E"},
      {"observation",
       obs("put pot on stove burner",
           "pot is inside robot gripper, kettle is on "
           "the left of first stove burner"),
       "First stove burner is occupied by kettle.", "C"},
      // The bare "stove burner" of the plan names the one burner the observation shows.
      {"observation",
       obs("put pot on stove burner",
           "nothing is inside robot gripper, pot is on "
           "top of first stove burner"),
       "It failed to execute (put_on, Pot, StoveBurner).", "C"},
      {"observation",
       obs("put pot on stove burner",
           "pot is inside robot gripper, first stove "
           "burner (turned off)"),
       "The robot failed to complete boil water because it was unable to perform put pot on "
       "stove burner at 00:41",
       "E"},
      {"observation",
       obs("put pot on stove burner",
           "nothing is inside robot gripper, first "
           "stove burner (turned off)"),
       "It forgot to pick up pot before trying to put pot on stove burner.", "E"},
      {"plan", plan("move to pot, put pot on stove burner"),
       "The plan lacks pick up pot ahead of put pot on stove burner", "E"},
  });
}

TEST(RuleChecker, UnreadableTextGetsNoLabelAndAReason) {
  PairRecord p{"waterPlant-7_pred_step_36_reflect_exp",
               "water plant",
               "observation",
               obs("pour liquid from pot into house plant", "nothing is inside robot gripper"),
               "The robot plan failed because there was no step in the plan to fill the pot.",
               "N"};
  RuleCheck r = check_pair(p);
  EXPECT_FALSE(r.label);
  EXPECT_EQ(r.unread_kind, "hypothesis not read");
  EXPECT_NE(r.reason.find("no explanation template"), std::string::npos);
  p.hypothesis = "dropped pot while moving";
  p.premise = "The robot saw a pot.";
  r = check_pair(p);
  EXPECT_FALSE(r.label);
  EXPECT_EQ(r.unread_kind, "premise not read");
  p.premise_type = "scene";
  EXPECT_FALSE(check_pair(p).label);
  EXPECT_EQ(pair_family(p.task_id), "robofail");
  EXPECT_EQ(pair_family("boilWater-h5l377nj-autogen_dropped_e"), "dropped_e");
  EXPECT_EQ(pair_family("boilWater-1"), "other");
}

TEST(RuleChecker, OptionsTurnOffTheReadersInferences) {
  const std::string dropped = obs("move to sink", "nothing is inside robot gripper");
  RuleCheckOptions no_presupposition;
  no_presupposition.presuppose_carried = false;
  EXPECT_EQ(label("observation", dropped, "pot was dropped by the robot"), "E");
  EXPECT_EQ(label("observation", dropped, "pot was dropped by the robot", no_presupposition), "N");
  const std::string burner = obs("put pot on stove burner",
                                 "nothing is inside robot gripper, pot is on top of first "
                                 "stove burner");
  RuleCheckOptions no_grounding;
  no_grounding.ground_bare_types = false;
  EXPECT_EQ(label("observation", burner, "It failed to execute (put_on, Pot, StoveBurner)."), "C");
  EXPECT_EQ(label("observation", burner, "It failed to execute (put_on, Pot, StoveBurner).",
                  no_grounding),
            "E");
}

// The generator's self-check: every pair it writes reads back to the label it gave.
TEST(RuleChecker, GeneratedPairsReadBackToTheirLabels) {
  GeneratorConfig config = read_generator_config(
      (testing::source_dir() / "configs" / "datagen" / "paper-cf.json").string());
  config.count = 200;
  std::vector<TaskSpec> library =
      read_task_library((testing::source_dir() / "configs" / "tasks").string());
  GenerationReport report;
  std::vector<PairRecord> pairs;
  for (const auto& t : triplets_of(generate(config, library, nullptr, &report))) {
    for (auto& p : triplet_pairs(t)) pairs.push_back(std::move(p));
  }
  ASSERT_EQ(pairs.size(), 400u);
  RuleCheckRun run = check_pairs(pairs);
  for (size_t i = 0; i < pairs.size(); ++i) {
    const RuleCheck& r = run.results[i];
    ASSERT_TRUE(r.label) << pairs[i].hypothesis << ": " << r.reason;
    EXPECT_EQ(to_string(*r.label), pairs[i].label)
        << pairs[i].premise << " | " << pairs[i].hypothesis << " | " << r.reason;
  }
  EXPECT_EQ(run.summary.total.read, 400);
  EXPECT_EQ(run.summary.total.agree, 400);
  EXPECT_EQ(run.summary.families.size(), 10u);
}

TEST(RuleChecker, CommandFilesAndErrors) {
  auto dir = testing::make_temp_dir("rules");
  std::vector<PairRecord> pairs = {
      {"boilWater-a-autogen_dropped_e", "boil water", "observation",
       obs("move to sink", "nothing is inside robot gripper"), "dropped pot while moving", "E"},
      {"boilWater-a-autogen_dropped_e", "boil water", "plan", plan("move to pot, pick up pot"),
       "dropped pot while moving", "C"},
      {"boilWater-1_gt_exp", "boil water", "plan", plan("move to pot"), "It was a bad day.", "N"}};
  write_pairs_tsv((dir / "pairs.tsv").string(), pairs);
  RulesOptions options;
  options.data = (dir / "pairs.tsv").string();
  options.out = (dir / "predictions.jsonl").string();
  options.report = (dir / "report.json").string();
  RuleCheckRun run = run_rules(options);
  EXPECT_EQ(run.summary.total.pairs, 3);
  EXPECT_EQ(run.summary.total.read, 2);
  EXPECT_EQ(run.summary.total.agree, 1);
  EXPECT_EQ(run.summary.unread_kinds.at("hypothesis not read"), 1);
  std::string lines = read_file(options.out);
  EXPECT_NE(lines.find(R"({"task_id":"boilWater-a-autogen_dropped_e","premise_type":"observation",)"
                       R"("label":"E","rule_read":true,)"),
            std::string::npos)
      << lines;
  EXPECT_NE(lines.find(R"("label":"N","rule_read":false,"rule_reason":"no explanation template)"),
            std::string::npos)
      << lines;
  Json report = Json::parse(read_file(options.report));
  EXPECT_EQ(report["total"]["agree"], 1);
  EXPECT_EQ(report["disagreements"].size(), 1u);
  EXPECT_EQ(report["unread"].size(), 1u);
  // Both dropped pairs read the same template; the unread text has none.
  ASSERT_EQ(report["forms"].size(), 1u) << report["forms"].dump();
  const Json& form = report["forms"].begin().value();
  EXPECT_EQ(form["pairs"], 2);
  EXPECT_EQ(form["agree"], 1);
  EXPECT_NE(report["forms"].begin().key().find("dropped"), std::string::npos)
      << report["forms"].dump();
  EXPECT_TRUE(run.results[2].form.empty());
  std::string summary = format_rule_summary(run.summary, options.data);
  EXPECT_NE(summary.find("dropped_e"), std::string::npos);
  EXPECT_NE(summary.find("robofail"), std::string::npos);
  // A triplet dataset gives two pairs per triplet.
  Triplet t;
  t.task_id = "boilWater-b-autogen_dropped_e";
  t.plan_until_failure = {"move to pot", "pick up pot", "move to sink"};
  t.action = "move to sink";
  t.observation = {"nothing is inside robot gripper"};
  t.explanation = "pot was dropped by the robot.";
  t.label = "E";
  t.l_plan_exp = "N";
  t.l_obs_exp = "E";
  write_triplets_json((dir / "cf.json").string(), {t});
  options.data = (dir / "cf.json").string();
  EXPECT_EQ(run_rules(options).summary.total.agree, 2);
  // Bad input names the file and the field.
  write_file_atomic(dir / "bad.json", R"([{"task_id": "boilWater-c", "label": "Q"}])");
  options.data = (dir / "bad.json").string();
  std::string err = testing::user_error_of([&] { run_rules(options); });
  EXPECT_NE(err.find("bad.json"), std::string::npos) << err;
  EXPECT_NE(err.find("record 0"), std::string::npos) << err;
  options.data = (dir / "missing.tsv").string();
  EXPECT_NE(testing::user_error_of([&] { run_rules(options); }).find("missing.tsv"),
            std::string::npos);
}

}  // namespace rule_checker_tests
}  // namespace cohex::rules
