// Reading generator configs (configs/datagen/*.json): the keys, their checks and defaults
// (generator/generator.h GeneratorConfig); the generation itself is generator.cpp.

#include <algorithm>
#include <filesystem>
#include <set>
#include <vector>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/paths.h"
#include "core/suggest.h"
#include "generator/generator.h"

namespace cohex::generator {

using rules::action_name;
using rules::ActionKind;
using rules::find_type;
using rules::kPickupable;
using rules::ObjectType;

namespace {

// The config's closed-choice and share keys; one wording for every such error.
void check_either(const std::string& where,
                  const char* key,
                  const std::string& value,
                  const char* a,
                  const char* b) {
  if (value == a || value == b) return;
  throw UserError(where + ": \"" + key + "\" must be \"" + a + "\" or \"" + b + "\", got \"" +
                  value + "\"");
}

void check_share(const std::string& where, const char* key, double value) {
  if (value < 0 || value > 1) throw UserError(where + ": \"" + key + "\" must be in [0, 1]");
}

void read_observation_options(const Json& j, const std::string& where, ObservationOptions* o) {
  JsonFields f(j, where);
  f.get("max_support_neighbours", &o->max_support_neighbours);
  f.get("max_spatial_neighbours", &o->max_spatial_neighbours);
  f.get("max_distractors", &o->max_distractors);
  f.get("inverse_phrasing", &o->inverse_phrasing);
  f.get("short_spatial_phrasing", &o->short_spatial_phrasing);
  f.get("shuffle", &o->shuffle);
  f.get("gripper_sentence", &o->gripper_sentence);
  f.get("dropped_on_floor_share", &o->dropped_on_floor_share);
  f.get("wrong_order_scene", &o->wrong_order_scene);
  f.finish();
  check_either(where, "wrong_order_scene", o->wrong_order_scene, "simulated", "intended");
  check_either(where, "gripper_sentence", o->gripper_sentence, "always", "relevant");
  check_share(where, "dropped_on_floor_share", o->dropped_on_floor_share);
  if (o->max_support_neighbours < 0 || o->max_spatial_neighbours < 0 || o->max_distractors < 0) {
    throw UserError(where + ": neighbour and distractor counts must be >= 0");
  }
  check_share(where, "inverse_phrasing", o->inverse_phrasing);
  check_share(where, "short_spatial_phrasing", o->short_spatial_phrasing);
}

void read_scale_options(const Json& j, const std::string& where, ScaleOptions* o) {
  JsonFields f(j, where);
  f.get("renumber_instances", &o->expansion.renumber_instances);
  f.get("substitute_types", &o->expansion.substitute_types);
  f.get("reorder_steps", &o->expansion.reorder_steps);
  f.get("insert_waypoints", &o->expansion.insert_waypoints);
  f.get("max_variants_per_task", &o->expansion.max_variants_per_task);
  f.get("scene_layouts", &o->scene_layouts);
  f.get("observation_draws", &o->observation_draws);
  f.finish();
  if (o->expansion.max_variants_per_task < 1) {
    throw UserError(where + ": \"max_variants_per_task\" must be >= 1");
  }
  if (o->scene_layouts < 1) throw UserError(where + ": \"scene_layouts\" must be >= 1");
  if (o->observation_draws < 1) throw UserError(where + ": \"observation_draws\" must be >= 1");
}

void read_injection_options(const Json& j, const std::string& where, InjectionOptions* o) {
  JsonFields f(j, where);
  f.get("blocker_types", &o->blocker_types);
  f.get("occupant_types", &o->occupant_types);
  f.get("max_swap_distance", &o->max_swap_distance);
  f.get("max_props_per_step", &o->max_props_per_step);
  f.get("missing_actions", &o->missing_actions);
  f.get("swap_unrelated", &o->swap_unrelated);
  f.get("blocking_puts", &o->blocking_puts);
  f.finish();
  for (const std::string& name : o->missing_actions) {
    bool known = false;
    for (int k = 0; k <= static_cast<int>(ActionKind::kPour); ++k) {
      known = known || name == action_name(static_cast<ActionKind>(k));
    }
    if (!known) {
      throw UserError(where + ": missing_actions: \"" + name +
                      "\" is not a REFLECT action name (e.g. pick_up, put_on, toggle_on)");
    }
  }
  for (const auto* list : {&o->blocker_types, &o->occupant_types}) {
    for (const auto& t : *list) {
      const ObjectType* type = find_type(t);
      if (!type || !type->has(kPickupable)) {
        throw UserError(where + ": \"" + t + "\" is not a pickupable ai2thor type");
      }
    }
  }
  if (o->max_swap_distance < 1) throw UserError(where + ": \"max_swap_distance\" must be >= 1");
}

}  // namespace

GeneratorConfig parse_generator_config(const Json& doc,
                                       const std::string& source,
                                       const std::string& base_dir) {
  GeneratorConfig c;
  JsonFields f(doc, source);
  std::string description, plan_style = "counterfactual";
  f.get("description", &description);
  f.get("tasks_dir", &c.tasks_dir);
  f.get("extra_tasks_dirs", &c.extra_tasks_dirs);
  f.get("tasks", &c.tasks);
  f.get("exclude_task_types", &c.exclude_task_types);
  f.get("count", &c.count);
  f.get("seed", &c.seed);
  f.get("task_weights", &c.task_weights);
  f.get("family_weights", &c.family_weights);
  f.get("extra_objects", &c.extra_objects);
  f.get("background_state_share", &c.background_state_share);
  f.get("seed_plan_share", &c.seed_plan_share);
  f.get("plan_style", &plan_style);
  f.get("authors_phrasing_share", &c.authors_phrasing_share);
  f.get("missing_c_unobserved_share", &c.missing_c_unobserved_share);
  f.get("contrast_share", &c.contrast_share);
  f.get("max_attempts", &c.max_attempts);
  f.get("continue_after_failure", &c.continue_after_failure);
  read_observation_options(f.object("observation"), source + ": observation", &c.observation);
  read_injection_options(f.object("injection"), source + ": injection", &c.injection);
  c.scale = doc.is_object() && doc.contains("scale");
  if (c.scale) read_scale_options(f.object("scale"), source + ": scale", &c.scale_options);
  f.finish();
  check_either(source, "plan_style", plan_style, "counterfactual", "robofail");
  c.plan_style = plan_style == "robofail" ? PlanStyle::kRoboFail : PlanStyle::kCounterfactual;
  if (c.count < 1) throw UserError(source + ": \"count\" must be >= 1");
  if (c.extra_objects < 0) throw UserError(source + ": \"extra_objects\" must be >= 0");
  check_share(source, "background_state_share", c.background_state_share);
  if (c.max_attempts < 1) throw UserError(source + ": \"max_attempts\" must be >= 1");
  check_share(source, "authors_phrasing_share", c.authors_phrasing_share);
  check_share(source, "missing_c_unobserved_share", c.missing_c_unobserved_share);
  check_share(source, "contrast_share", c.contrast_share);
  if (c.scale && c.contrast_share > 0) {
    throw UserError(source + ": \"contrast_share\" is a setting of the plain generator; the " +
                    "\"scale\" generator draws its records from a deck and makes no partners");
  }
  check_share(source, "seed_plan_share", c.seed_plan_share);
  for (const auto& [k, w] : c.task_weights) {
    if (w < 0) throw UserError(source + ": task_weights: \"" + k + "\" must be >= 0");
  }
  std::vector<std::string> variants;
  for (Family fam : kAllFamilies) {
    for (bool c_variant : {false, true}) variants.push_back(family_variant_name(fam, c_variant));
  }
  for (const auto& [k, w] : c.family_weights) {
    if (std::find(variants.begin(), variants.end(), k) == variants.end()) {
      throw UserError(source + ": family_weights: unknown key \"" + k + "\"" +
                      did_you_mean(k, variants, '"') +
                      " (expected <family>_e or <family>_c with family one of action-failed, "
                      "blocking, dropped, missing, wrong_order)");
    }
    if (w < 0) throw UserError(source + ": family_weights: \"" + k + "\" must be >= 0");
  }
  auto resolve = [&](std::string* dir) {
    if (!dir->empty() && std::filesystem::path(*dir).is_relative()) {
      *dir = (std::filesystem::path(base_dir) / *dir).lexically_normal().string();
    }
  };
  resolve(&c.tasks_dir);
  for (std::string& dir : c.extra_tasks_dirs) {
    if (dir.empty()) throw UserError(source + ": \"extra_tasks_dirs\" holds an empty path");
    resolve(&dir);
  }
  return c;
}

GeneratorConfig read_generator_config(const std::string& path) {
  auto base = std::filesystem::path(path).parent_path().string();
  return parse_generator_config(read_json_file(path), path, base.empty() ? "." : base);
}

std::vector<TaskSpec> read_generator_library(const GeneratorConfig& config) {
  std::string tasks_dir =
      config.tasks_dir.empty() ? (cohex::configs_dir() / "tasks").string() : config.tasks_dir;
  std::vector<TaskSpec> library = read_task_library(tasks_dir);
  for (const std::string& dir : config.extra_tasks_dirs) {
    for (TaskSpec& t : read_task_library(dir)) {
      for (const TaskSpec& have : library) {
        if (have.name == t.name || have.task_type == t.task_type) {
          throw UserError(t.source + ": task \"" + t.name + "\" (" + t.task_type +
                          ") is already in the library, from " + have.source);
        }
      }
      library.push_back(std::move(t));
    }
  }
  return library;
}

std::vector<const TaskSpec*> selected_tasks(const GeneratorConfig& config,
                                            const std::vector<TaskSpec>& library) {
  std::vector<const TaskSpec*> excluded;
  for (const std::string& name : config.exclude_task_types) {
    const TaskSpec* t = find_task(library, name);
    if (!t) {
      throw UserError("datagen config: exclude_task_types: \"" + name +
                      "\" is not in the task library");
    }
    excluded.push_back(t);
  }
  auto is_excluded = [&](const TaskSpec* t) {
    return std::find(excluded.begin(), excluded.end(), t) != excluded.end();
  };
  std::vector<const TaskSpec*> tasks;
  if (config.tasks.empty()) {
    for (const auto& t : library) {
      if (!is_excluded(&t)) tasks.push_back(&t);
    }
  } else {
    for (const auto& name : config.tasks) {
      const TaskSpec* t = find_task(library, name);
      if (!t) throw UserError("datagen config: task \"" + name + "\" is not in the task library");
      if (is_excluded(t)) {
        throw UserError("datagen config: task \"" + name +
                        "\" is listed in both \"tasks\" and \"exclude_task_types\"");
      }
      tasks.push_back(t);
    }
  }
  if (tasks.empty()) throw UserError("datagen config: exclude_task_types leaves no task to draw");
  return tasks;
}

std::pair<Verdict, Verdict> label_record(const Episode& ep,
                                         int step,
                                         const std::vector<ObservationItem>& observation,
                                         const std::vector<Proposition>& claims) {
  std::vector<Action> resolved;
  for (int k = 0; k <= step; ++k) resolved.push_back(ep.steps[static_cast<size_t>(k)].resolved);
  const EpisodeStep& s = ep.steps[static_cast<size_t>(step)];
  std::vector<Proposition> facts;
  for (const auto& item : observation)
    facts.insert(facts.end(), item.facts.begin(), item.facts.end());
  Proposition attempt;
  attempt.pred = Pred::kAttempt;
  attempt.actions = {s.resolved};
  facts.push_back(attempt);
  StepContext ctx{s.resolved, s.carried};
  return {label_plan_pair(plan_facts(resolved), claims),
          label_observation_pair(facts, claims, ctx)};
}

}  // namespace cohex::generator
