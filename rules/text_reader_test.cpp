// The text reader: object names, plan steps, observation sentences and premises in the
// authors' and cohex's renderings read back into the propositions they state; every explanation
// phrasing of explanations.cpp and every template of the authors' CounterFactual file read back
// into its claim; free text comes back unread with a reason.

#include "rules/text_reader.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "data/pairs.h"
#include "generator/episode.h"
#include "generator/failures.h"
#include "generator/task_library.h"
#include "tests/testing.h"

namespace cohex::rules {

using generator::Episode;
using generator::EpisodeStep;
using generator::Family;
using generator::Injection;
using generator::ObservationOptions;
using generator::Rng;
using generator::explain;
using generator::observe;
using generator::phrasing_count;
using generator::read_task_library;
using generator::refinement_template;
using generator::run_episode;

using data::observation_premise;
using data::plan_premise;
using data::Triplet;
namespace text_reader_tests {

Proposition P(const std::string& s) { return parse_proposition(s, "test"); }
Action A(const std::string& thor) { return parse_action(thor, "test"); }

std::string joined(const std::vector<Proposition>& ps) {
  std::string s;
  for (const auto& p : ps) s += (s.empty() ? "" : " ") + p.to_string();
  return s;
}

// The facts a sentence states, or "UNREAD: <reason>".
std::string facts_of(const std::string& sentence, const ReaderOptions& options = {}) {
  auto r = read_observation_sentence(sentence, options, nullptr);
  return r ? joined(*r.value) : "UNREAD: " + r.reason;
}

// The claims an explanation states, or "UNREAD: <reason>".
std::string claims_of(const std::string& explanation) {
  auto r = read_explanation(explanation);
  return r ? joined(r.value->claims) : "UNREAD: " + r.reason;
}

TEST(TextReader, ObjectNames) {
  EXPECT_EQ(read_object_name("fourth stove burner", false), "StoveBurner-4");
  EXPECT_EQ(read_object_name("countertop", false), "CounterTop");
  EXPECT_EQ(read_object_name("bread slice", false), "BreadSliced");
  EXPECT_EQ(read_object_name("tv stand", false), "TVStand");
  // ai2thor types in any case (the authors' "pot is on top of TVStand", REFLECT's forms).
  EXPECT_EQ(read_object_name("TVStand", false), "TVStand");
  EXPECT_EQ(read_object_name("coffeemachine", false), "CoffeeMachine");
  EXPECT_EQ(read_object_name("StoveBurner-4", false), "StoveBurner-4");
  EXPECT_EQ(read_object_name("SinkBasin", false), "Sink");
  // Names outside the catalogue only where allowed (premises), never function words.
  EXPECT_EQ(read_object_name("glass bottle", false), std::nullopt);
  EXPECT_EQ(read_object_name("glass bottle", true), "GlassBottle");
  EXPECT_EQ(read_object_name("LaundryHamper", true), "LaundryHamper");
  EXPECT_EQ(read_object_name("the pot", true), std::nullopt);
  EXPECT_EQ(read_object_name("robot gripper", true), std::nullopt);
  EXPECT_EQ(read_object_name("pot is", true), std::nullopt);
  EXPECT_EQ(read_object_name("", true), std::nullopt);
}

TEST(TextReader, ActionsInEveryStyleRoundTrip) {
  const std::vector<Action> actions = {A("(navigate_to_obj, StoveBurner-4)"),
                                       A("(pick_up, BreadSliced)"),
                                       A("(put_on, Pot, StoveBurner-4)"),
                                       A("(put_in, Mug, CoffeeMachine)"),
                                       A("(toggle_on, Faucet)"),
                                       A("(toggle_off, CoffeeMachine)"),
                                       A("(open_obj, Microwave)"),
                                       A("(close_obj, Fridge)"),
                                       A("(slice_obj, Bread)"),
                                       A("(crack_obj, Egg)"),
                                       A("(pour, Mug, Sink)"),
                                       A("(put_on, Mug, CounterTop)")};
  for (const auto& a : actions) {
    for (PlanStyle style : {PlanStyle::kCounterfactual, PlanStyle::kRoboFail}) {
      auto r = read_action_text(plan_text(a, style));
      ASSERT_TRUE(r) << plan_text(a, style) << ": " << r.reason;
      EXPECT_EQ(to_key(*r.value), to_key(a)) << plan_text(a, style);
    }
    auto r = read_action_text(to_thor(a));
    ASSERT_TRUE(r) << to_thor(a);
    EXPECT_EQ(to_key(*r.value), to_key(a));
  }
  EXPECT_FALSE(read_action_text("(frobnicate, Pot)"));
  EXPECT_FALSE(read_action_text("put the pot in the sink"));
  EXPECT_FALSE(read_action_text("(pick_up, Unicorn)"));
}

TEST(TextReader, ObservationSentencesOfTheAuthors) {
  EXPECT_EQ(facts_of("nothing is inside robot gripper"), "gripper_empty()");
  EXPECT_EQ(facts_of("mug is inside robot gripper"), "holding(Mug)");
  EXPECT_EQ(facts_of("mug (filled with water and clean)"),
            "state(Mug, filled_water) state(Mug, clean)");
  EXPECT_EQ(facts_of("microwave (closed and turned on)"),
            "state(Microwave, closed) state(Microwave, on)");
  EXPECT_EQ(facts_of("egg (not sliced and not cracked)"),
            "state(Egg, not_sliced) state(Egg, not_cracked)");
  EXPECT_EQ(facts_of("sink (filled with liquid)"), "state(Sink, filled_water)");
  EXPECT_EQ(facts_of("pot is on top of  fourth stove burner"), "on_top(Pot, StoveBurner-4)");
  EXPECT_EQ(facts_of("plate is below fridge"), "on_top(Fridge, Plate)");
  EXPECT_EQ(facts_of("mug is above Cup"), "on_top(Mug, Cup)");
  EXPECT_EQ(facts_of("egg is inside fridge"), "inside(Egg, Fridge)");
  EXPECT_EQ(facts_of("pot is on the left of potato"), "left_of(Pot, Potato)");
  EXPECT_EQ(facts_of("pan is on the right of kettle"), "left_of(Kettle, Pan)");
  EXPECT_EQ(facts_of("sink on the right of side table"), "left_of(SideTable, Sink)");
  EXPECT_EQ(facts_of("bread on the left of shelf"), "left_of(Bread, Shelf)");
  EXPECT_EQ(facts_of("toaster beside shelf"), "beside(Toaster, Shelf)");
  EXPECT_EQ(facts_of("second countertop is beside cabinet"), "beside(CounterTop-2, Cabinet)");
  EXPECT_EQ(facts_of("pot is on top of TVStand"), "on_top(Pot, TVStand)");
  EXPECT_EQ(facts_of("fourth stove burner is beside scrub brush"),
            "beside(StoveBurner-4, ScrubBrush)");
  EXPECT_EQ(facts_of("fourth stove burner"), "");
  // Unknown objects only where the options allow them; unknown states never.
  ReaderOptions strict;
  strict.unknown_premise_objects = false;
  EXPECT_EQ(facts_of("fourth stove burner is beside scrub brush", strict).rfind("UNREAD", 0), 0u);
  EXPECT_EQ(facts_of("house plant (filled with wine)").rfind("UNREAD", 0), 0u);
  EXPECT_EQ(facts_of("the robot is confused").rfind("UNREAD", 0), 0u);
}

// The facts with beside(X, Y) written in one order: the relation is symmetric (the rules read
// it so) and "sink is beside egg" renders beside(Egg, Sink) backwards.
std::string symmetric(std::vector<Proposition> facts) {
  for (auto& f : facts) {
    if (f.pred == Pred::kBeside) std::sort(f.objects.begin(), f.objects.end());
  }
  return joined(facts);
}

// Every plan of the task libraries (RoboFail's ten and the extended ones), observed at every
// step with every edge read forwards, then backwards, then without "is": each sentence reads
// back into the facts observe() attached to it.
TEST(TextReader, ObservationSentencesOfCohexReadBackIntoTheirFacts) {
  int sentences = 0;
  for (const char* dir : {"tasks", "tasks-extended"}) {
    for (const auto& task : read_task_library((testing::source_dir() / "configs" / dir).string())) {
      for (const auto& variant : task.variants) {
        Episode ep = run_episode(variant.scene, variant.plan, variant.goal);
        for (double inverse : {0.0, 1.0}) {
          ObservationOptions opt;
          opt.inverse_phrasing = inverse;
          opt.short_spatial_phrasing = inverse;
          opt.max_distractors = 3;
          Rng rng(5);
          for (const auto& step : ep.steps) {
            for (const auto& item : observe(step.after, step.resolved, step.carried, opt, &rng)) {
              auto read = read_observation_sentence(item.sentence, {}, nullptr);
              ASSERT_TRUE(read) << task.name << ": " << read.reason;
              EXPECT_EQ(symmetric(*read.value), symmetric(item.facts)) << item.sentence;
              ++sentences;
            }
          }
        }
      }
    }
  }
  EXPECT_GT(sentences, 1000);
}

TEST(TextReader, Premises) {
  Triplet t;
  t.task_id = "boilWater-abc-autogen_missing_e";
  t.plan_until_failure = {"move to pot", "move to stove burner", "put pot on fourth stove burner"};
  t.action = "put pot on fourth stove burner";
  t.observation = {"nothing is inside robot gripper", "pot (empty and clean)",
                   "fourth stove burner is beside sink"};
  auto obs = read_observation_premise(observation_premise(t));
  ASSERT_TRUE(obs) << obs.reason;
  EXPECT_EQ(to_key(obs.value->attempt), "put_on(Pot, StoveBurner-4)");
  EXPECT_EQ(joined(obs.value->facts),
            "gripper_empty() state(Pot, empty) state(Pot, clean) beside(StoveBurner-4, Sink)");
  EXPECT_EQ(obs.value->objects, (std::vector<std::string>{"Pot", "StoveBurner-4", "Sink"}));
  auto plan = read_plan_premise(plan_premise(t));
  ASSERT_TRUE(plan) << plan.reason;
  EXPECT_EQ(plan.value->task_type, "boil water");
  ASSERT_EQ(plan.value->steps.size(), 3u);
  EXPECT_EQ(to_key(plan.value->steps[1]), "navigate_to_obj(StoveBurner)");
  // RoboFail's plan style (lower-cased by plan_premise).
  auto rf = read_plan_premise(
      "To water plant, robot has this plan - move to pot, toggle on faucet, pour liquid from pot "
      "into house plant.");
  ASSERT_TRUE(rf) << rf.reason;
  EXPECT_EQ(to_key(rf.value->steps[2]), "pour(Pot, HousePlant)");
  // What is not a premise, or has a sentence nobody can read, is unread with the reason.
  auto bad = read_observation_premise("The robot sees a pot.");
  EXPECT_FALSE(bad);
  EXPECT_NE(bad.reason.find("Robot attempts to"), std::string::npos);
  auto bad_item =
      read_observation_premise("Robot attempts to pick up pot. Robot sees pot (filled with wine).");
  EXPECT_FALSE(bad_item);
  EXPECT_NE(bad_item.reason.find("filled with wine"), std::string::npos);
  auto bad_step = read_plan_premise("To boil water, robot has this plan - levitate pot.");
  EXPECT_FALSE(bad_step);
  EXPECT_NE(bad_step.reason.find("levitate pot"), std::string::npos);
}

// Every template of the authors' CounterFactual_generated.json, as it appears there.
TEST(TextReader, TheAuthorsExplanationTemplates) {
  const std::vector<std::pair<const char*, const char*>> cases = {
      // wrong_order
      {"The robot fails because it turn on second stove burner before doing - put pot on fourth "
       "stove burner",
       "before(toggle_on(StoveBurner-2), put_on(Pot, StoveBurner-4))"},
      {"Wrong plan - put mug in coffee machine after turn on coffee machine",
       "before(toggle_on(CoffeeMachine), put_in(Mug, CoffeeMachine))"},
      // dropped
      {"Robot failed to keep pot in the gripper while moving to sink.", "dropped(Pot)"},
      {"The robot failed to do boil water because it dropped pot while moving to fourth stove "
       "burner",
       "dropped(Pot)"},
      {"bread slice was dropped by the robot.", "dropped(BreadSliced)"},
      {"dropped mug while moving", "dropped(Mug)"},
      // blocking
      {"Robot could not pick up pot because egg is blocking pot", "blocking(Egg, Pot)"},
      {"The robot failed to perform (pick_up, BreadSliced) because fridge is blocking bread slice",
       "blocking(Fridge, BreadSliced)"},
      {"pot is being blocked by fridge", "blocking(Fridge, Pot)"},
      {"bowl is blocking plate", "blocking(Bowl, Plate)"},
      // action-failed
      {"Failed to do (put_in, Mug, CoffeeMachine)", "failed(put_in(Mug, CoffeeMachine))"},
      {"The robot failed to complete boil water because it failed to execute (pick_up, Pot)",
       "failed(pick_up(Pot))"},
      {"The robot failed to perform heat potato because it failed to execute (open_obj, "
       "Microwave).",
       "failed(open_obj(Microwave))"},
      {"The robot failed to perform boil water because did not put_in pot",
       "failed(put_in(Pot, ?))"},
      {"The robot failed to perform make coffee because did not toggle_off coffee machine",
       "failed(toggle_off(CoffeeMachine))"},
      // missing (the first template's slots are swapped: see text_reader_explanations.cpp)
      {"Robot failed to execute - pick up pot) because it did not do put pot on fourth stove "
       "burner before executing it.",
       "missing_before(pick_up(Pot), put_on(Pot, StoveBurner-4))"},
      {"The robot can't turn on microwave without doing close microwave before.",
       "missing_before(close_obj(Microwave), toggle_on(Microwave))"},
      {"The robot failed because the step of pick up knife is missing before put knife on second "
       "countertop",
       "missing_before(pick_up(Knife), put_on(Knife, CounterTop-2))"},
      {"The robot failed because there is no pick up potato action in the plan before put potato "
       "on plate.",
       "missing_before(pick_up(Potato), put_on(Potato, Plate))"},
  };
  for (const auto& [text, want] : cases) EXPECT_EQ(claims_of(text), want) << text;
}

// explain() in every phrasing (lead-in × clause) of every family reads back into the claim, with
// the actions as the plan writes them.
TEST(TextReader, EveryCohexPhrasingReadsBackIntoItsClaim) {
  auto injection = [](Family family, Action step_action, Proposition claim,
                      std::vector<Action> written) {
    Injection inj;
    inj.family = family;
    EpisodeStep step;
    step.action = step_action;
    step.resolved = step_action;
    step.time_s = 41;
    inj.episode.steps = {step};
    inj.explained_step = 0;
    inj.claim = std::move(claim);
    inj.claim_written = std::move(written);
    return inj;
  };
  const Action put = A("(put_on, Pot, StoveBurner)");
  const Action pick = A("(pick_up, Pot)");
  const Action nav = A("(navigate_to_obj, Sink)");
  struct Case {
    Injection inj;
    std::string want;
  };
  const std::vector<Case> cases = {
      {injection(Family::kWrongOrder, put, P("before(put_on(Pot, StoveBurner-1), pick_up(Pot))"),
                 {put, pick}),
       "before(put_on(Pot, StoveBurner), pick_up(Pot))"},
      {injection(Family::kDropped, nav, P("dropped(BreadSliced)"), {}), "dropped(BreadSliced)"},
      {injection(Family::kBlocking, pick, P("blocking(Egg, Pot)"), {}), "blocking(Egg, Pot)"},
      {injection(Family::kBlocking, put, P("occupied(StoveBurner-1, Kettle)"), {}),
       "occupied(StoveBurner-1, Kettle)"},
      {injection(Family::kBlocking, A("(put_in, Mug, CoffeeMachine)"),
                 P("occupied(CoffeeMachine, Cup)"), {}),
       "occupied(CoffeeMachine, Cup)"},
      {injection(Family::kActionFailed, A("(toggle_off, Faucet)"), P("failed(toggle_off(Faucet))"),
                 {A("(toggle_off, Faucet)")}),
       "failed(toggle_off(Faucet))"},
      {injection(Family::kActionFailed, A("(pour, Mug, Sink)"), P("failed(pour(Mug, Sink))"),
                 {A("(pour, Mug, Sink)")}),
       "failed(pour(Mug, Sink))"},
      {injection(Family::kMissing, put,
                 P("missing_before(pick_up(Pot), put_on(Pot, StoveBurner-1))"), {pick, put}),
       "missing_before(pick_up(Pot), put_on(Pot, StoveBurner))"},
      {injection(Family::kMissing, A("(toggle_on, Microwave)"),
                 P("missing_before(close_obj(Microwave), toggle_on(Microwave))"),
                 {A("(close_obj, Microwave)"), A("(toggle_on, Microwave)")}),
       "missing_before(close_obj(Microwave), toggle_on(Microwave))"},
  };
  for (const auto& c : cases) {
    for (const std::string task : {"boil water", "make coffee"}) {
      for (int k = 0; k < phrasing_count(c.inj.family); ++k) {
        const std::string text = explain(c.inj, task, k);
        EXPECT_EQ(claims_of(text), c.want) << text;
      }
    }
  }
  // The paper's refinement template.
  EXPECT_EQ(claims_of(refinement_template("boil water", "put pot in sink", "00:41")),
            "failed(put_in(Pot, Sink))");
}

TEST(TextReader, FreeTextIsUnread) {
  for (const char* text :
       {"The robot plan failed because there was no step in the plan to actually fill the pot "
        "with water from the faucet before pouring it into the house plant.",
        "Wrong plan - pot is put on countertop instead of inside sink",
        "The robot failed to put the pan on the first stove burner because there was already a "
        "pot on it.",
        "The robot failed to heat the potato because it did not turn on the microwave.", "",
        "   ."}) {
    auto r = read_explanation(text);
    EXPECT_FALSE(r) << text << " read as " << (r ? joined(r.value->claims) : "");
    EXPECT_FALSE(r.reason.empty());
  }
  // An explanation about an object cohex does not know is not read either.
  EXPECT_FALSE(read_explanation("unicorn is blocking pot"));
}

}  // namespace text_reader_tests
}  // namespace cohex::rules
