// The free-text reader: each cue yields its claim from sentences written here in the style of
// LLM failure explanations (none is taken from the authors' data); text with no cue stays
// unread; and the rule checker, asked to, labels free text by the paper's rules against a plan
// or an observation, binding the failing step, a put's kind and the moment the text describes.

#include "rules/free_text_reader.h"

#include <gtest/gtest.h>

#include "rules/rule_checker.h"

namespace cohex::rules {
namespace free_text_tests {

// The claims of a text as to_string() forms, in reading order; "unread" when none.
std::vector<std::string> claims(const std::string& text) {
  auto r = read_free_text_explanation(text);
  if (!r) return {"unread"};
  std::vector<std::string> out;
  for (const auto& c : r.value->claims) out.push_back(c.to_string());
  return out;
}

using V = std::vector<std::string>;

TEST(FreeTextReader, HoldingFromMisidentification) {
  EXPECT_EQ(claims("The robot mistook the apple for a tomato and picked up the apple instead."),
            V({"holding(Apple)"}));
  EXPECT_EQ(claims("The robot mis-identified a bowl as the mug."), V({"holding(Bowl)"}));
  EXPECT_EQ(claims("It failed to pick up the kettle and instead picked up a pan."),
            V({"failed(pick_up(Kettle))", "holding(Pan)"}));
  EXPECT_EQ(claims("The failure happened because the cup was still inside the robot's gripper."),
            V({"holding(Cup)"}));
}

TEST(FreeTextReader, StatesLocationsAndDrops) {
  EXPECT_EQ(claims("The pot was already filled with water, so nothing more could be added."),
            V({"state(Pot, filled_water)"}));
  EXPECT_EQ(claims("The robot tried to pour from an empty kettle."), V({"state(Kettle, empty)"}));
  EXPECT_EQ(claims("The bread slice ended up on top of the toaster."),
            V({"on_top(BreadSliced, Toaster)"}));
  EXPECT_EQ(claims("It failed because there was already a pan on the first stove burner."),
            V({"on_top(Pan, StoveBurner-1)"}));
  // A plate holds what lies "in" it on top, as observations write it; a pan holds inside.
  EXPECT_EQ(claims("An apple is inside the plate."), V({"on_top(Apple, Plate)"}));
  EXPECT_EQ(claims("An egg is inside the pan."), V({"inside(Egg, Pan)"}));
  EXPECT_EQ(claims("The robot dropped the egg on its way to the stove."), V({"dropped(Egg)"}));
  // Negated states assert nothing.
  EXPECT_EQ(claims("The sink was not empty yet."), V({"unread"}));
}

TEST(FreeTextReader, MissingStepsAndOrder) {
  // "never D" names the failing step as the one that needed D: the consequence's action when
  // the sentence has one, else the placeholder the rule checker binds.
  EXPECT_EQ(claims("The robot never opened the fridge, so the egg could not be put in the "
                   "fridge."),
            V({"missing_before(open_obj(Fridge), put_in(Egg, Fridge))"}));
  const auto placeholder = claims("The robot did not open the cabinet.");
  ASSERT_EQ(placeholder.size(), 1u);
  EXPECT_NE(placeholder[0].find(kFailingStep), std::string::npos) << placeholder[0];
  EXPECT_EQ(claims("The robot turned on the stove burner before putting the pot on it."),
            V({"before(toggle_on(StoveBurner), put_on(Pot, StoveBurner))"}));
  EXPECT_EQ(claims("It should have closed the fridge before trying to toggle on the microwave."),
            V({"missing_before(close_obj(Fridge), toggle_on(Microwave))"}));
  // Passive clauses, and "B after A".
  EXPECT_EQ(claims("Wrong order - the faucet is turned on before the cup is put in the sink."),
            V({"before(toggle_on(Faucet), put_in(Cup, Sink))"}));
  EXPECT_EQ(claims("The robot put the cup in the microwave after the microwave was turned on."),
            V({"before(toggle_on(Microwave), put_in(Cup, Microwave))"}));
}

TEST(FreeTextReader, TextWithoutACueIsUnread) {
  auto r = read_free_text_explanation("The task failed due to an unexpected error in planning.");
  EXPECT_FALSE(r);
  EXPECT_NE(r.reason.find("no free-text cue"), std::string::npos);
  EXPECT_FALSE(read_free_text_explanation(""));
}

std::string rule_label(const std::string& premise_type,
                       const std::string& premise,
                       const std::string& text,
                       bool free_text = true) {
  PairRecord p{"warmWater-1_gt_step_9_gt_exp", "warm water", premise_type, premise, text, "N"};
  RuleCheckOptions o;
  o.free_text = free_text;
  RuleCheck r = check_pair(p, o);
  return r.label ? to_string(*r.label) : "unread";
}

TEST(FreeTextRules, OffByDefault) {
  const std::string premise =
      "Robot attempts to pick up cup. Robot sees bowl is inside robot "
      "gripper.";
  const std::string text = "The robot picked up the bowl instead of the cup.";
  EXPECT_EQ(rule_label("observation", premise, text, /*free_text=*/false), "unread");
  EXPECT_EQ(rule_label("observation", premise, text), "E");
}

TEST(FreeTextRules, ObservationsDecideSceneClaims) {
  const std::string text = "The robot failed to pick up the cup and instead picked up a bowl.";
  EXPECT_EQ(
      rule_label("observation",
                 "Robot attempts to pick up cup. Robot sees bowl is inside robot gripper.", text),
      "E");
  EXPECT_EQ(
      rule_label("observation",
                 "Robot attempts to pick up cup. Robot sees cup is inside robot gripper.", text),
      "C");
  // A plan shows no gripper: neutral.
  EXPECT_EQ(
      rule_label("plan", "To warm water, robot has this plan - move to cup, pick up cup.", text),
      "N");
  // The text names a failed pick-up; an observation of another step is another moment.
  EXPECT_EQ(rule_label("observation",
                       "Robot attempts to move to microwave. Robot sees cup is inside robot "
                       "gripper.",
                       text),
            "N");
}

TEST(FreeTextRules, PlansDecideMissingStepsAndOrder) {
  const std::string never =
      "The robot never opened the microwave, as a result, the cup cannot "
      "be put inside the microwave.";
  EXPECT_EQ(rule_label("plan",
                       "To warm water, robot has this plan - move to cup, pick up cup, move to "
                       "microwave, put cup in microwave.",
                       never),
            "E");
  EXPECT_EQ(rule_label("plan",
                       "To warm water, robot has this plan - move to microwave, open microwave, "
                       "move to cup, pick up cup, move to microwave, put cup in microwave.",
                       never),
            "C");
  // Failing at the move, before the put that needed the microwave open: neutral.
  EXPECT_EQ(rule_label("plan",
                       "To warm water, robot has this plan - move to cup, pick up cup, move to "
                       "microwave.",
                       never),
            "N");
  // The failing step binds "did not D" without a consequence; a step missing before a move
  // is no claim.
  const std::string no_open = "The robot did not open the fridge.";
  EXPECT_EQ(rule_label("plan",
                       "To store egg, robot has this plan - move to egg, pick up egg, "
                       "move to fridge, put egg in fridge.",
                       no_open),
            "E");
  EXPECT_EQ(rule_label("plan",
                       "To store egg, robot has this plan - move to egg, pick up egg, "
                       "move to fridge.",
                       no_open),
            "N");
  // A put's kind follows the plan's step of the same object and target.
  EXPECT_EQ(rule_label("observation",
                       "Robot attempts to put cup on countertop. Robot sees cup is inside robot "
                       "gripper.",
                       "The robot failed to put the cup inside the countertop."),
            "E");
  const std::string order = "The robot turned on the microwave before it tried to open it.";
  EXPECT_EQ(rule_label("plan",
                       "To warm water, robot has this plan - move to microwave, toggle on "
                       "microwave, open microwave.",
                       order),
            "E");
  EXPECT_EQ(rule_label("plan",
                       "To warm water, robot has this plan - move to microwave, open microwave, "
                       "toggle on microwave.",
                       order),
            "C");
}

}  // namespace free_text_tests
}  // namespace cohex::rules
