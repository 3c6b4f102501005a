#pragma once
// The task library: one JSON file per RoboFail task type in configs/tasks/,
// each with a scene (objects, initial states, relations), a few scene variants, a correct plan
// in REFLECT's action syntax and the goal that the plan must reach in the simulator.
//
// File format (every key checked; unknown keys are errors):
//   {"name": "boil water", "task_type": "boilWater",
//    "objects": [{"id": "CounterTop-1", "area": "counter"},
//                {"id": "Pot", "on": "CounterTop-1", "states": ["empty", "clean"]}, ...],
//    "relations": [["Pot", "left_of", "Potato"]],
//    "plan": ["(navigate_to_obj, Pot)", ...], "goal": ["on_top(Pot, StoveBurner-4)", ...],
//    "distractors": {"types": ["Apple"], "surfaces": ["CounterTop-1"]},
//    "variants": [{"id": "burner-4", "objects": [...], "relations": [...], "plan": [...],
//                  "goal": [...]}]}
// A variant's objects replace the task's objects of the same id and add the others; its
// relations are added; its plan and goal replace the task's when given.

#include <string>
#include <vector>

#include "rules/actions.h"
#include "rules/propositions.h"
#include "rules/world.h"

namespace cohex::generator {

using rules::Action;
using rules::Proposition;
using rules::Scene;

/// One scene variant of a task with its correct plan and goal.
struct TaskVariant {
  std::string id;                 // unique within the task, e.g. "burner-4"
  Scene scene;                    // the initial scene (a Floor is always added)
  std::vector<Action> plan;       // the correct plan, as written
  std::vector<Proposition> goal;  // scene facts that hold after the plan
};

/// One RoboFail task type.
struct TaskSpec {
  std::string name;       // lower-case words, e.g. "boil water"
  std::string task_type;  // the task_id prefix, e.g. "boilWater"
  std::string source;     // the file it came from
  std::vector<TaskVariant> variants;
  std::vector<std::string> distractor_types;     // object types the generator may add
  std::vector<std::string> distractor_surfaces;  // where it may put them
};

/// Parses a task document; errors are UserErrors naming `source` and the key.
TaskSpec parse_task(const Json& doc, const std::string& source);

/// Reads one task file.
TaskSpec read_task_file(const std::string& path);

/// Reads every *.json in `dir`, sorted by file name; UserError when there is none or two share
/// a name or task type.
std::vector<TaskSpec> read_task_library(const std::string& dir);

/// The task whose name ("boil water") or task type ("boilWater") is `key`; nullptr if none.
const TaskSpec* find_task(const std::vector<TaskSpec>& library, const std::string& key);

/// The goal facts that do not hold in `scene` (empty when the goal is reached).
std::vector<Proposition> unmet_goal(const Scene& scene, const std::vector<Proposition>& goal);

}  // namespace cohex::generator
