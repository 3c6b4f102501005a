// The symbolic household: every task plan of configs/tasks reaches its goal; preconditions
// and effects behave as ai2thor's; every injected failure makes the plan fail at the recorded
// step; observations follow the paper's filter and parse back into the same facts.

#include <gtest/gtest.h>

#include <algorithm>

#include "generator/episode.h"
#include "generator/failures.h"
#include "generator/seed_episodes.h"
#include "generator/task_library.h"
#include "tests/testing.h"

namespace cohex::generator {

using rules::execute;
using rules::Fill;
using rules::holds_in;
using rules::parse_action;
using rules::parse_observation_sentence;
using rules::parse_plan_text;
using rules::parse_proposition;
using rules::plan_text;
using rules::PlanStyle;
using rules::resolve_action;
using rules::StepOutcome;
namespace {

std::vector<TaskSpec> task_library() {
  return read_task_library((testing::source_dir() / "configs" / "tasks").string());
}

Action A(const std::string& thor) { return parse_action(thor, "test"); }

TEST(Simulator, LibraryHasTheTenRoboFailTasks) {
  auto lib = task_library();
  std::vector<std::string> names;
  for (const auto& t : lib) names.push_back(t.name);
  for (const char* want : {"boil water", "heat potato", "make coffee", "toast bread", "water plant",
                           "cook egg", "switch devices", "make salad", "warm water", "store egg"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  }
  for (const auto& t : lib) EXPECT_GE(t.variants.size(), 2u) << t.name;
}

TEST(Simulator, EveryTaskPlanReachesItsGoal) {
  for (const auto& t : task_library()) {
    for (const auto& v : t.variants) {
      Episode ep = run_episode(v.scene, v.plan, v.goal);
      EXPECT_EQ(ep.failure_step, -1)
          << t.name << "/" << v.id << " fails at step " << ep.failure_step << ": "
          << (ep.steps.empty() ? "" : ep.steps.back().reason);
      for (const auto& u : ep.unmet)
        ADD_FAILURE() << t.name << "/" << v.id << ": " << u.to_string();
      EXPECT_TRUE(ep.goal_reached());
    }
  }
}

TEST(Simulator, PreconditionsAndEffects) {
  const TaskSpec* t = nullptr;
  auto lib = task_library();
  t = find_task(lib, "heat potato");
  ASSERT_NE(t, nullptr);
  Scene s = t->variants[0].scene;
  // Not in reach before navigating.
  EXPECT_FALSE(execute(&s, resolve_action(s, A("(pick_up, Potato)"))).ok);
  ASSERT_TRUE(execute(&s, resolve_action(s, A("(navigate_to_obj, Potato)"))).ok);
  // Something on top blocks the pick-up.
  Scene blocked = s;
  apply_edit(&blocked, {"Apple", Relation::kOnTop, "Potato"}, "test");
  StepOutcome o = execute(&blocked, resolve_action(blocked, A("(pick_up, Potato)")));
  EXPECT_FALSE(o.ok);
  EXPECT_EQ(o.reason, "apple is on top of potato");
  ASSERT_TRUE(execute(&s, resolve_action(s, A("(pick_up, Potato)"))).ok);
  // One object in the gripper at most.
  EXPECT_FALSE(execute(&s, resolve_action(s, A("(pick_up, Plate)"))).ok);
  ASSERT_TRUE(execute(&s, resolve_action(s, A("(put_on, Potato, Plate)"))).ok);
  // A plate carries what lies on it.
  ASSERT_TRUE(execute(&s, resolve_action(s, A("(pick_up, Plate)"))).ok);
  ASSERT_TRUE(execute(&s, resolve_action(s, A("(navigate_to_obj, Microwave)"))).ok);
  EXPECT_EQ(s.area_of("Potato"), "counter");
  // A closed microwave takes nothing; a running one cannot be opened.
  o = execute(&s, resolve_action(s, A("(put_in, Plate, Microwave)")));
  EXPECT_FALSE(o.ok);
  EXPECT_EQ(o.reason, "microwave is closed");
  Scene running = s;
  running.find("Microwave")->state.on = true;
  EXPECT_FALSE(execute(&running, resolve_action(running, A("(open_obj, Microwave)"))).ok);
  ASSERT_TRUE(execute(&s, resolve_action(s, A("(open_obj, Microwave)"))).ok);
  // One object fits in the microwave.
  Scene full = s;
  apply_edit(&full, {"Bowl", Relation::kInside, "Microwave"}, "test");
  o = execute(&full, resolve_action(full, A("(put_in, Plate, Microwave)")));
  EXPECT_EQ(o.reason, "microwave is occupied by bowl");
  ASSERT_TRUE(execute(&s, resolve_action(s, A("(put_in, Plate, Microwave)"))).ok);
  EXPECT_FALSE(execute(&s, resolve_action(s, A("(toggle_on, Microwave)"))).ok) << "open";
  ASSERT_TRUE(execute(&s, resolve_action(s, A("(close_obj, Microwave)"))).ok);
  ASSERT_TRUE(execute(&s, resolve_action(s, A("(toggle_on, Microwave)"))).ok);
  EXPECT_TRUE(s.find("Potato")->state.cooked);
  EXPECT_TRUE(holds_in(s, parse_proposition("inside(Potato, Microwave)", "test")));
}

TEST(Simulator, WaterAndCoffee) {
  auto lib = task_library();
  const TaskSpec* t = find_task(lib, "makeCoffee");
  ASSERT_NE(t, nullptr);
  const TaskVariant& v = t->variants[0];
  Episode ep = run_episode(v.scene, v.plan, v.goal);
  ASSERT_TRUE(ep.goal_reached());
  // Step 4 turns the faucet on: the mug in the sink fills with water and is rinsed clean.
  const Object* mug = ep.steps[4].after.find("Mug");
  EXPECT_EQ(mug->state.fill, Fill::kWater);
  EXPECT_FALSE(mug->state.dirty);
  // Step 7 pours it out; step 10 runs the coffee machine.
  EXPECT_EQ(ep.steps[7].after.find("Mug")->state.fill, Fill::kEmpty);
  EXPECT_EQ(ep.steps[10].after.find("Mug")->state.fill, Fill::kCoffee);
  // Slicing needs a knife in hand.
  const TaskSpec* toast = find_task(lib, "toast bread");
  Scene s = toast->variants[0].scene;
  execute(&s, resolve_action(s, A("(navigate_to_obj, Bread)")));
  StepOutcome o = execute(&s, resolve_action(s, A("(slice_obj, Bread)")));
  EXPECT_EQ(o.reason, "there is no knife inside robot gripper");
}

TEST(Simulator, EveryInjectedFailureFailsAtTheRecordedStep) {
  InjectionOptions opt;
  int total = 0;
  for (const auto& t : task_library()) {
    for (const auto& v : t.variants) {
      for (Family f : kAllFamilies) {
        for (bool c : {false, true}) {
          Rng rng(7);
          auto injections = enumerate_injections(v.scene, v.plan, v.goal, f, c, opt, &rng);
          std::string where = t.name + "/" + v.id + "/" + family_name(f) + (c ? "_c" : "_e");
          EXPECT_FALSE(injections.empty()) << where;
          for (const auto& inj : injections) {
            ++total;
            // Replay from scratch: the plan fails exactly at the recorded step.
            Episode replay =
                run_episode(v.scene, inj.plan, v.goal, inj.fault.step >= 0 ? &inj.fault : nullptr);
            ASSERT_GE(replay.failure_step, 0) << where;
            EXPECT_EQ(replay.failure_step, inj.episode.failure_step) << where;
            EXPECT_FALSE(replay.goal_reached()) << where;
            EXPECT_FALSE(replay.steps.back().ok);
            EXPECT_FALSE(replay.steps.back().reason.empty());
            if (inj.fault.step >= 0) {
              EXPECT_EQ(replay.failure_step, inj.fault.step) << where;
            }
            EXPECT_LE(inj.explained_step, replay.failure_step) << where;
            // The explained step is the failure, except where the claim is refuted by a step
            // that went well (action-failed_c and the later-failure variant of missing_c).
            if (inj.cause != "failed later") {
              EXPECT_EQ(inj.explained_step, replay.failure_step) << where;
            }
          }
        }
      }
    }
  }
  EXPECT_GT(total, 1000);
}

TEST(Simulator, ObservationFollowsThePapersFilter) {
  auto lib = task_library();
  const TaskVariant& v = find_task(lib, "boil water")->variants[0];
  Episode ep = run_episode(v.scene, v.plan, v.goal);
  ObservationOptions opt;
  opt.shuffle = false;
  opt.inverse_phrasing = 0;
  Rng rng(3);
  // Step 8 puts the pot on the fourth burner: the pot, the burner, the gripper; the sink and
  // the potato have no edge to them any more.
  const EpisodeStep& s = ep.steps[8];
  auto items = observe(s.after, s.resolved, s.carried, opt, &rng);
  std::vector<std::string> sentences;
  for (const auto& i : items) sentences.push_back(i.sentence);
  EXPECT_EQ(sentences,
            (std::vector<std::string>{
                "nothing is inside robot gripper", "fourth stove burner (turned off)",
                "pot (filled with water and clean)", "pot is on top of fourth stove burner"}));
  // Step 1 picks the pot up: it is in the gripper, its old neighbours are gone.
  items = observe(ep.steps[1].after, ep.steps[1].resolved, ep.steps[1].carried, opt, &rng);
  ASSERT_FALSE(items.empty());
  EXPECT_EQ(items[0].sentence, "pot is inside robot gripper");
  EXPECT_EQ(items[0].facts[0].to_string(), "holding(Pot)");
}

// "relevant" says the gripper's state only where the step's outcome rests on it, as
// the authors' observations do; a fallen object may be out of view (dropped_on_floor_share).
TEST(Simulator, ObservationSaysTheGripperWhereTheStepRestsOnIt) {
  auto lib = task_library();
  const TaskVariant& v = find_task(lib, "boil water")->variants[0];
  ObservationOptions opt;
  opt.shuffle = false;
  opt.inverse_phrasing = 0;
  opt.gripper_sentence = "relevant";
  Rng rng(3);
  auto sentences = [&](const Episode& ep, int step) {
    const EpisodeStep& s = ep.steps.at(static_cast<size_t>(step));
    std::vector<std::string> out;
    for (const auto& i : observe(s.after, s.resolved, s.carried, opt, &rng))
      out.push_back(i.sentence);
    return out;
  };
  auto has = [](const std::vector<std::string>& list, const std::string& sentence) {
    return std::find(list.begin(), list.end(), sentence) != list.end();
  };
  const Episode ok = run_episode(v.scene, v.plan, v.goal);
  // Step 8 puts the pot on the burner and it arrives; step 4 toggles the faucet: nothing rests on
  // the gripper. Step 1 picks the pot up, step 7 carries it: the gripper is said.
  EXPECT_EQ(sentences(ok, 8), (std::vector<std::string>{"fourth stove burner (turned off)",
                                                        "pot (filled with water and clean)",
                                                        "pot is on top of fourth stove burner"}));
  EXPECT_FALSE(has(sentences(ok, 4), "nothing is inside robot gripper"));
  EXPECT_TRUE(has(sentences(ok, 1), "pot is inside robot gripper"));
  EXPECT_TRUE(has(sentences(ok, 7), "pot is inside robot gripper"));
  // A put that does not arrive: the pot is still held, and that is said.
  Fault failed_put;
  failed_put.step = 8;
  failed_put.suppress = true;
  EXPECT_TRUE(has(sentences(run_episode(v.scene, v.plan, v.goal, &failed_put), 8),
                  "pot is inside robot gripper"));
  // Dropped on the way: the empty gripper is said; the pot on the floor unless out of view.
  Fault drop;
  drop.step = 7;
  drop.drop = true;
  const Episode dropped = run_episode(v.scene, v.plan, v.goal, &drop);
  ASSERT_EQ(dropped.failure_step, 7);
  const auto seen = sentences(dropped, 7);
  EXPECT_TRUE(has(seen, "nothing is inside robot gripper"));
  EXPECT_TRUE(has(seen, "pot is on top of floor"));
  opt.dropped_on_floor_share = 0;
  for (const auto& s : sentences(dropped, 7)) {
    EXPECT_EQ(s.find("pot"), std::string::npos) << s;  // out of view: not spoken of at all
  }
  EXPECT_TRUE(has(sentences(dropped, 7), "nothing is inside robot gripper"));
}

// The authors' wrong-order observations show the attempted step's effect as if it had
// succeeded; intended_scene() is that scene, and the scene as it ran when the step succeeded.
TEST(Simulator, IntendedSceneAppliesTheFailedStepsEffect) {
  auto lib = task_library();
  const TaskVariant& v = find_task(lib, "boil water")->variants[0];
  const Episode ok = run_episode(v.scene, v.plan, v.goal);
  ASSERT_TRUE(ok.steps[1].ok);
  EXPECT_EQ(intended_scene(ok.steps[1]).edges(), ok.steps[1].after.edges());
  // The pick-up of the pot (step 1) fails: the pot stays where it was, the gripper empty...
  Fault grasp;
  grasp.step = 1;
  grasp.suppress = true;
  const Episode failed = run_episode(v.scene, v.plan, v.goal, &grasp);
  ASSERT_EQ(failed.failure_step, 1);
  const EpisodeStep& s = failed.steps[1];
  EXPECT_TRUE(s.after.held().empty());
  // ...and the intended scene has it in the gripper, as the successful run does.
  const Scene intended = intended_scene(s);
  EXPECT_EQ(intended.held(), "Pot");
  EXPECT_EQ(intended.edges(), ok.steps[1].after.edges());
  // A put whose receptacle the scene lacks changes nothing (no receptacle to show it in).
  EpisodeStep odd = ok.steps[8];
  odd.ok = false;
  odd.resolved.target = "NoSuchThing";
  EXPECT_EQ(intended_scene(odd).edges(), odd.after.edges());
}

TEST(Simulator, SentencesAndPlanStepsParseBack) {
  ObservationOptions opt;
  opt.inverse_phrasing = 0.5;
  opt.max_distractors = 3;
  Rng rng(11);
  int checked = 0;
  for (const auto& t : task_library()) {
    for (const auto& v : t.variants) {
      Episode ep = run_episode(v.scene, v.plan, v.goal);
      for (const auto& s : ep.steps) {
        auto parsed = parse_plan_text(plan_text(s.action));
        ASSERT_TRUE(parsed.has_value()) << plan_text(s.action);
        EXPECT_EQ(plan_text(*parsed), plan_text(s.action));
        auto rf = parse_plan_text(plan_text(s.action, PlanStyle::kRoboFail));
        ASSERT_TRUE(rf.has_value()) << plan_text(s.action, PlanStyle::kRoboFail);
        EXPECT_EQ(plan_text(*rf), plan_text(s.action));
        for (const auto& item : observe(s.after, s.resolved, s.carried, opt, &rng)) {
          if (item.facts.empty()) continue;  // a bare object name
          auto back = parse_observation_sentence(item.sentence);
          ASSERT_TRUE(back.has_value()) << item.sentence;
          EXPECT_EQ(back->facts, item.facts) << item.sentence;
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 500);
}

TEST(Simulator, TaskFileErrorsNameTheProblem) {
  auto bad = [](const std::string& text) {
    try {
      parse_task(Json::parse(text), "bad.json");
    } catch (const UserError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(
      bad(R"json({"name": "x", "task_type": "x", "variants": [{"id": "a", "plan": ["(fly, Pot)"],
               "goal": ["holding(Pot)"], "objects": [{"id": "Pot", "area": "a"}]}]})json")
          .find("unknown action \"fly\""),
      std::string::npos);
  EXPECT_NE(bad(R"json({"name": "x", "task_type": "x", "colour": 1, "variants": []})json")
                .find("unknown key \"colour\""),
            std::string::npos);
  EXPECT_NE(bad(R"json({"name": "x", "task_type": "x", "variants": [{"id": "a",
               "plan": ["(pick_up, Pot)"], "goal": ["holding(Pot)"],
               "objects": [{"id": "Pot", "on": "Table"}]}]})json")
                .find("\"Table\" is not in the scene"),
            std::string::npos);
}

}  // namespace
}  // namespace cohex::generator
