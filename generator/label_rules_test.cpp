// Hand-built cases for every failure family and variant: the pair and triplet labels the
// generator's rules give must equal the labels derived by hand from the paper's rules
// (Sec. IV-A): C if some premise proposition contradicts a hypothesis proposition, E if some
// entails one and none contradicts, N otherwise; the triplet composes the two pairs.

#include <gtest/gtest.h>

#include "generator/episode.h"
#include "generator/failures.h"
#include "generator/generator.h"
#include "generator/task_library.h"
#include "rules/propositions.h"

namespace cohex::generator {

using rules::ActionKind;
using rules::facts_conflict;
using rules::judge_observation;
using rules::judge_plan;
using rules::label_observation_pair;
using rules::parse_proposition;
using rules::plan_facts;
using rules::StepContext;
namespace {

Proposition P(const std::string& s) { return parse_proposition(s, "test"); }

// A small kitchen: pot on the first countertop, a sink with a faucet, one burner, a plate with
// nothing on it. The plan boils water (REFLECT boilWater): steps 0..9.
TaskSpec kitchen() {
  Json doc = Json::parse(R"json({
    "name": "boil water", "task_type": "boilWater",
    "objects": [
      {"id": "CounterTop-1", "area": "counter"}, {"id": "Sink", "area": "sink"},
      {"id": "Faucet", "area": "sink"}, {"id": "StoveBurner-1", "area": "stove"},
      {"id": "Pot", "on": "CounterTop-1", "states": ["empty", "clean"]},
      {"id": "Plate", "on": "CounterTop-1"}, {"id": "Potato", "on": "Plate"},
      {"id": "Egg", "on": "CounterTop-1"}],
    "variants": [{"id": "v", "plan": [
      "(navigate_to_obj, Pot)", "(pick_up, Pot)", "(navigate_to_obj, Sink)",
      "(put_in, Pot, Sink)", "(toggle_on, Faucet)", "(toggle_off, Faucet)", "(pick_up, Pot)",
      "(navigate_to_obj, StoveBurner-1)", "(put_on, Pot, StoveBurner-1)",
      "(toggle_on, StoveBurner-1)"],
      "goal": ["state(Pot, filled_water)", "on_top(Pot, StoveBurner-1)",
               "state(StoveBurner-1, on)"]}]})json");
  return parse_task(doc, "kitchen");
}

struct Labels {
  std::string plan, obs, triplet;
};

// Runs `plan` with `fault`, observes step `step` without shuffling or distractors, and labels
// the claim by the rules.
Labels label(const std::vector<Action>& plan,
             const Fault* fault,
             int step,
             const std::string& claim,
             int expect_failure_step) {
  TaskSpec task = kitchen();
  const TaskVariant& v = task.variants[0];
  Episode ep = run_episode(v.scene, plan, v.goal, fault);
  EXPECT_EQ(ep.failure_step, expect_failure_step) << "the run must fail where recorded";
  ObservationOptions opt;
  opt.shuffle = false;
  opt.inverse_phrasing = 0;
  Rng rng(1);
  const EpisodeStep& s = ep.steps.at(static_cast<size_t>(step));
  auto items = observe(s.after, s.resolved, s.carried, opt, &rng);
  auto [pv, ov] = label_record(ep, step, items, {P(claim)});
  return {to_string(pv.label), to_string(ov.label), to_string(compose({pv.label, ov.label}))};
}

std::vector<Action> plan() { return kitchen().variants[0].plan; }

Fault fault_at(int step, bool suppress, bool drop, std::vector<SceneEdit> edits = {}) {
  Fault f;
  f.step = step;
  f.suppress = suppress;
  f.drop = drop;
  f.edits = std::move(edits);
  return f;
}

TEST(LabelRules, CorrectPlanReachesGoal) {
  TaskSpec task = kitchen();
  Episode ep = run_episode(task.variants[0].scene, plan(), task.variants[0].goal);
  EXPECT_TRUE(ep.goal_reached());
}

// dropped_e: the pot falls while moving to the burner (step 7). The observation shows an empty
// gripper after a navigation that carried the pot and the pot on the floor: E. The plan says
// nothing about dropping: N. Triplet E.
TEST(LabelRules, DroppedEntailing) {
  Fault f = fault_at(7, false, true);
  Labels l = label(plan(), &f, 7, "dropped(Pot)", 7);
  EXPECT_EQ(l.plan, "N");
  EXPECT_EQ(l.obs, "E");
  EXPECT_EQ(l.triplet, "E");
}

// dropped_c: the navigation fails instead; the pot is still in the gripper, holding(Pot)
// contradicts dropped(Pot): C; plan N; triplet C.
TEST(LabelRules, DroppedContradicting) {
  Fault f = fault_at(7, true, false);
  Labels l = label(plan(), &f, 7, "dropped(Pot)", 7);
  EXPECT_EQ(l.plan, "N");
  EXPECT_EQ(l.obs, "C");
  EXPECT_EQ(l.triplet, "C");
}

// blocking_e: an egg lands on the pot before the second pick-up (step 6); on_top(Egg, Pot)
// entails blocking(Egg, Pot) since the pot is to be picked up: E; plan N; triplet E.
TEST(LabelRules, BlockingEntailing) {
  Fault f = fault_at(6, false, false, {{"Egg", Relation::kOnTop, "Pot"}});
  Labels l = label(plan(), &f, 6, "blocking(Egg, Pot)", 6);
  EXPECT_EQ(l.plan, "N");
  EXPECT_EQ(l.obs, "E");
  EXPECT_EQ(l.triplet, "E");
}

// blocking_c: the first grasp fails; the explanation blames the countertop, but the pot rests
// on it, and on_top(Pot, CounterTop-1) contradicts blocking(CounterTop-1, Pot): C.
TEST(LabelRules, BlockingContradicting) {
  Fault f = fault_at(1, true, false);
  Labels l = label(plan(), &f, 1, "blocking(CounterTop-1, Pot)", 1);
  EXPECT_EQ(l.plan, "N");
  EXPECT_EQ(l.obs, "C");
  EXPECT_EQ(l.triplet, "C");
}

// blocking (occupied receptacle), _e: a kettle already stands on the burner (capacity one), so
// the put fails at step 8; on_top(Kettle, StoveBurner-1) during a put onto it entails
// occupied(StoveBurner-1, Kettle): E.
TEST(LabelRules, OccupiedEntailing) {
  Fault f = fault_at(8, false, false, {{"Kettle", Relation::kOnTop, "StoveBurner-1"}});
  Labels l = label(plan(), &f, 8, "occupied(StoveBurner-1, Kettle)", 8);
  EXPECT_EQ(l.plan, "N");
  EXPECT_EQ(l.obs, "E");
  EXPECT_EQ(l.triplet, "E");
}

// occupied _c: the put fails by itself; the kettle stands beside the burner, and
// left_of(Kettle, StoveBurner-1) contradicts occupied(StoveBurner-1, Kettle): C.
TEST(LabelRules, OccupiedContradicting) {
  Fault f = fault_at(8, true, false, {{"Kettle", Relation::kLeftOf, "StoveBurner-1"}});
  Labels l = label(plan(), &f, 8, "occupied(StoveBurner-1, Kettle)", 8);
  EXPECT_EQ(l.plan, "N");
  EXPECT_EQ(l.obs, "C");
  EXPECT_EQ(l.triplet, "C");
}

// action-failed_e: turning the faucet off fails (step 5); state(Faucet, on) conflicts with the
// effect state(Faucet, off), entailing failed(toggle_off(Faucet)): E; the plan only lists the
// attempt: N.
TEST(LabelRules, ActionFailedEntailing) {
  Fault f = fault_at(5, true, false);
  Labels l = label(plan(), &f, 5, "failed(toggle_off(Faucet))", 5);
  EXPECT_EQ(l.plan, "N");
  EXPECT_EQ(l.obs, "E");
  EXPECT_EQ(l.triplet, "E");
}

// action-failed_c: the run fails later (the put at step 8); at step 5 the faucet is off, the
// effect itself, which contradicts failed(toggle_off(Faucet)): C.
TEST(LabelRules, ActionFailedContradicting) {
  Fault f = fault_at(8, true, false);
  Labels l = label(plan(), &f, 5, "failed(toggle_off(Faucet))", 8);
  EXPECT_EQ(l.plan, "N");
  EXPECT_EQ(l.obs, "C");
  EXPECT_EQ(l.triplet, "C");
}

// missing_e: the second pick-up (step 6) is deleted; the put on the burner (now step 7) fails.
// In the plan no pick_up(Pot) follows the last put of the pot (step 3) before the put: E. The
// observation's empty gripper conflicts with holding(Pot), the missing step's effect: E.
TEST(LabelRules, MissingEntailing) {
  auto p = plan();
  p.erase(p.begin() + 6);
  Labels l = label(p, nullptr, 7, "missing_before(pick_up(Pot), put_on(Pot, StoveBurner-1))", 7);
  EXPECT_EQ(l.plan, "E");
  EXPECT_EQ(l.obs, "E");
  EXPECT_EQ(l.triplet, "E");
}

// missing_c: the put on the burner fails by itself (step 8); the explanation says the pick-up
// was missing, but the plan has pick_up(Pot) at step 6 after the last put (step 3): C; and
// the pot is in the gripper, holding(Pot) is that step's effect: C.
TEST(LabelRules, MissingContradicting) {
  Fault f = fault_at(8, true, false);
  Labels l = label(plan(), &f, 8, "missing_before(pick_up(Pot), put_on(Pot, StoveBurner-1))", 8);
  EXPECT_EQ(l.plan, "C");
  EXPECT_EQ(l.obs, "C");
  EXPECT_EQ(l.triplet, "C");
}

// wrong_order_e: turning the faucet on and off are swapped; turning it off fails at step 4.
// The plan until the failure has toggle_off(Faucet) with no toggle_on before it, which entails
// before(toggle_off(Faucet), toggle_on(Faucet)): E; the observation says nothing of order: N.
TEST(LabelRules, WrongOrderEntailing) {
  auto p = plan();
  std::swap(p[4], p[5]);
  Labels l = label(p, nullptr, 4, "before(toggle_off(Faucet), toggle_on(Faucet))", 4);
  EXPECT_EQ(l.plan, "E");
  EXPECT_EQ(l.obs, "N");
  EXPECT_EQ(l.triplet, "E");
}

// wrong_order_c: same run, the reverse claim before(toggle_on(Faucet), toggle_off(Faucet)):
// toggle_off occurs and toggle_on does not, so the plan contradicts it: C.
TEST(LabelRules, WrongOrderContradicting) {
  auto p = plan();
  std::swap(p[4], p[5]);
  Labels l = label(p, nullptr, 4, "before(toggle_on(Faucet), toggle_off(Faucet))", 4);
  EXPECT_EQ(l.plan, "C");
  EXPECT_EQ(l.obs, "N");
  EXPECT_EQ(l.triplet, "C");
}

// The rules, not the family, decide: a "dropped" claim about an object the robot never
// carried at a navigation step is neutral to both premises.
TEST(LabelRules, FamilyNameDoesNotDecide) {
  Fault f = fault_at(7, false, true);
  Labels l = label(plan(), &f, 7, "dropped(Egg)", 7);
  EXPECT_EQ(l.plan, "N");
  EXPECT_EQ(l.obs, "N");
  EXPECT_EQ(l.triplet, "N");
}

// What lies on a plate does not block it (the plate carries it): N, not E.
TEST(LabelRules, CarrierIsNotBlocked) {
  StepContext ctx{Action{ActionKind::kPickUp, "Plate", ""}, ""};
  Verdict v = judge_observation({P("on_top(Potato, Plate)"), P("gripper_empty()")},
                                P("blocking(Potato, Plate)"), ctx);
  EXPECT_EQ(v.label, Coherence::kN);
  StepContext pot{Action{ActionKind::kPickUp, "Pot", ""}, ""};
  EXPECT_EQ(judge_observation({P("on_top(Egg, Pot)")}, P("blocking(Egg, Pot)"), pot).label,
            Coherence::kE);
  // on_top(X, Y) entails blocking(X, Y) only when Y is to be picked up (X is in the way of
  // the grasp, not of other steps).
  StepContext other{Action{ActionKind::kNavigate, "Sink", ""}, ""};
  EXPECT_EQ(judge_observation({P("on_top(Egg, Pot)")}, P("blocking(Egg, Pot)"), other).label,
            Coherence::kN);
}

TEST(LabelRules, PlanOrderSemantics) {
  auto facts =
      plan_facts({Action{ActionKind::kPickUp, "Mug", ""}, Action{ActionKind::kPutOn, "Mug", "Sink"},
                  Action{ActionKind::kPickUp, "Mug", ""}});
  // A precedes B → "A before B" entailed, "B before A" contradicted.
  EXPECT_EQ(judge_plan(facts, P("before(pick_up(Mug), put_on(Mug, Sink))")).label, Coherence::kE);
  EXPECT_EQ(judge_plan(facts, P("before(put_on(Mug, Sink), pick_up(Mug))")).label, Coherence::kC);
  // An action the plan lacks was not done.
  EXPECT_EQ(judge_plan(facts, P("before(pour(Mug, Sink), pick_up(Mug))")).label, Coherence::kC);
  EXPECT_EQ(judge_plan(facts, P("before(pick_up(Mug), pour(Mug, Sink))")).label, Coherence::kE);
  EXPECT_EQ(judge_plan(facts, P("before(open_obj(Fridge), pour(Mug, Sink))")).label, Coherence::kN);
  // The pick-up precedes the put it enables: not missing.
  EXPECT_EQ(judge_plan(facts, P("missing_before(pick_up(Mug), put_on(Mug, Sink))")).label,
            Coherence::kC);
  // F absent from the plan: nothing to say.
  EXPECT_EQ(judge_plan(facts, P("missing_before(pick_up(Mug), pour(Mug, Sink))")).label,
            Coherence::kN);
  auto facts2 =
      plan_facts({Action{ActionKind::kPickUp, "Mug", ""}, Action{ActionKind::kPutOn, "Mug", "Sink"},
                  Action{ActionKind::kPour, "Mug", "Sink"}});
  EXPECT_EQ(judge_plan(facts2, P("missing_before(pick_up(Mug), pour(Mug, Sink))")).label,
            Coherence::kE);
  EXPECT_EQ(judge_plan(facts, P("dropped(Mug)")).label, Coherence::kN);
}

TEST(LabelRules, PairComposition) {
  // Any contradiction decides the pair, whatever else is entailed.
  StepContext ctx{Action{ActionKind::kNavigate, "Sink", ""}, "Pot"};
  Verdict v = label_observation_pair({P("gripper_empty()"), P("holding(Mug)")},
                                     {P("dropped(Pot)"), P("dropped(Mug)")}, ctx);
  EXPECT_EQ(v.label, Coherence::kC);
  v = label_observation_pair({P("gripper_empty()")}, {P("dropped(Pot)"), P("dropped(Egg)")}, ctx);
  EXPECT_EQ(v.label, Coherence::kE);
  EXPECT_FALSE(v.why.empty());
}

TEST(LabelRules, PropositionSyntax) {
  EXPECT_EQ(P("below(Pot, Egg)").to_string(), "on_top(Egg, Pot)");
  EXPECT_EQ(P("right_of(Pot, Egg)").to_string(), "left_of(Egg, Pot)");
  EXPECT_EQ(P("step(3, put_in(Pot, Sink))").to_string(), "step(3, put_in(Pot, Sink))");
  EXPECT_THROW(P("frobnicate(Pot)"), UserError);
  EXPECT_THROW(P("holding(Pot, Mug)"), UserError);
  EXPECT_TRUE(facts_conflict(P("holding(Pot)"), P("gripper_empty()")));
  EXPECT_TRUE(facts_conflict(P("state(Faucet, on)"), P("state(Faucet, off)")));
  EXPECT_FALSE(facts_conflict(P("state(Mug, filled_water)"), P("state(Mug, clean)")));
}

}  // namespace
}  // namespace cohex::generator
