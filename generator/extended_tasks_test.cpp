// The extended task library: configs/tasks-extended holds household task
// types beyond RoboFail's ten, kept out of configs/tasks so that configs whose `tasks` list is
// empty (all-tasks.json, the quickstart) still take exactly the ten. Every task must load, be
// new, reach its goal in the simulator, and give the generator records of most families.

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "data/pairs.h"
#include "generator/episode.h"
#include "generator/failures.h"
#include "generator/generator.h"
#include "generator/seed_episodes.h"
#include "generator/task_library.h"
#include "tests/testing.h"

namespace cohex::generator {

using data::kPaperUnseenTaskTypes;
using data::task_type_of;
using rules::parse_observation_sentence;
using rules::parse_plan_text;
using rules::plan_text;
namespace {

std::string configs(const std::string& rel) {
  return (testing::source_dir() / "configs" / rel).string();
}

const std::vector<TaskSpec>& extended() {
  static const std::vector<TaskSpec> lib = read_task_library(configs("tasks-extended"));
  return lib;
}

TEST(ExtendedTasks, LibraryHasTwentyNewTaskTypes) {
  auto robofail = read_task_library(configs("tasks"));
  ASSERT_GE(extended().size(), 20u);
  for (const auto& t : extended()) {
    EXPECT_EQ(find_task(robofail, t.name), nullptr) << t.name << " is one of the ten";
    EXPECT_EQ(find_task(robofail, t.task_type), nullptr) << t.task_type << " is one of the ten";
    // The plan premise ("To <task type>, ...") and the unseen-task filter both read the name
    // back from the task_id prefix.
    EXPECT_EQ(task_type_of(t.task_type + "-x"), t.name) << t.task_type;
    for (const auto& unseen : kPaperUnseenTaskTypes) EXPECT_NE(t.name, unseen);
    EXPECT_GE(t.variants.size(), 2u) << t.name;
  }
}

TEST(ExtendedTasks, EveryPlanReachesItsGoal) {
  for (const auto& t : extended()) {
    for (const auto& v : t.variants) {
      // A goal that already holds would let any plan, even an empty one, pass.
      EXPECT_FALSE(unmet_goal(v.scene, v.goal).empty()) << t.name << "/" << v.id;
      Episode ep = run_episode(v.scene, v.plan, v.goal);
      EXPECT_EQ(ep.failure_step, -1)
          << t.name << "/" << v.id << " fails at step " << ep.failure_step << ": "
          << (ep.steps.empty() ? "" : ep.steps.back().reason);
      for (const auto& u : ep.unmet) {
        ADD_FAILURE() << t.name << "/" << v.id << ": " << u.to_string();
      }
    }
  }
}

// As Simulator.EveryInjectedFailureFailsAtTheRecordedStep for the ten: each family and
// variant has injections in some scene variant of every task (washing a plate that carries no
// leftover offers nothing to block), and each replays to a failure at its recorded step.
TEST(ExtendedTasks, EveryInjectedFailureFailsAtTheRecordedStep) {
  InjectionOptions opt;
  int total = 0;
  for (const auto& t : extended()) {
    for (Family f : kAllFamilies) {
      for (bool c : {false, true}) {
        const std::string where = t.name + "/" + family_name(f) + (c ? "_c" : "_e");
        int found = 0;
        for (const auto& v : t.variants) {
          Rng rng(7);
          for (const auto& inj : enumerate_injections(v.scene, v.plan, v.goal, f, c, opt, &rng)) {
            ++found;
            Episode replay =
                run_episode(v.scene, inj.plan, v.goal, inj.fault.step >= 0 ? &inj.fault : nullptr);
            ASSERT_GE(replay.failure_step, 0) << where << "/" << v.id;
            EXPECT_EQ(replay.failure_step, inj.episode.failure_step) << where << "/" << v.id;
            EXPECT_LE(inj.explained_step, replay.failure_step) << where << "/" << v.id;
          }
        }
        EXPECT_GT(found, 0) << where;
        total += found;
      }
    }
  }
  EXPECT_GT(total, 2000);
}

// The seed-episode parsers must read the new objects' plan steps and sentences (cabinet,
// shelf, keychain, ...) back into the same actions and facts, as they do for the ten.
TEST(ExtendedTasks, PlanStepsAndSentencesParseBack) {
  ObservationOptions opt;
  opt.inverse_phrasing = 0.5;
  Rng rng(5);
  int checked = 0;
  for (const auto& t : extended()) {
    for (const auto& v : t.variants) {
      Episode ep = run_episode(v.scene, v.plan, v.goal);
      for (const auto& s : ep.steps) {
        auto parsed = parse_plan_text(plan_text(s.action));
        ASSERT_TRUE(parsed.has_value()) << t.name << ": " << plan_text(s.action);
        EXPECT_EQ(plan_text(*parsed), plan_text(s.action));
        for (const auto& item : observe(s.after, s.resolved, s.carried, opt, &rng)) {
          if (item.facts.empty()) continue;  // a bare object name
          auto back = parse_observation_sentence(item.sentence);
          ASSERT_TRUE(back.has_value()) << t.name << ": " << item.sentence;
          EXPECT_EQ(back->facts, item.facts) << item.sentence;
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(ExtendedTasks, EveryTaskYieldsRecordsOfMostFamilies) {
  GeneratorConfig config = read_generator_config(configs("datagen/new-tasks.json"));
  // The config's own library, so that its tasks_dir is what is tested.
  auto library = read_task_library(config.tasks_dir);
  ASSERT_EQ(library.size(), extended().size());
  config.count = 10 * static_cast<int>(library.size());
  GenerationReport report;
  auto records = generate(config, library, nullptr, &report);
  EXPECT_EQ(report.generated, config.count);
  EXPECT_TRUE(report.warnings.empty()) << report.warnings.front();
  std::map<std::string, std::set<std::string>> families;
  for (const auto& r : records) families[r.task->name].insert(family_name(r.injection.family));
  for (const auto& t : library) {
    EXPECT_GE(families[t.name].size(), 3u) << t.name << " gives records of too few families";
  }
}

}  // namespace
}  // namespace cohex::generator
