#pragma once
// The counterfactual generator: samples a task, a scene variant and a
// failure family, injects the failure in the simulator, renders the plan until the failure,
// the filtered observation and an explanation, labels both pairs with the proposition rules,
// and keeps the record when its rule label is the one the variant stands for (_e → E, _c → C)
// and neither of its (premise, hypothesis) pairs was generated before. Deterministic given
// the seed (std::mt19937_64 and our own helpers, see rng.h).

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "data/triplet.h"
#include "generator/episode.h"
#include "generator/failures.h"
#include "generator/scale_variants.h"
#include "generator/seed_episodes.h"
#include "generator/task_library.h"

namespace cohex::generator {

using rules::PlanStyle;
using rules::Verdict;

/// The "scale" object of a generator config (generator/scale.h): generation from a deck
/// of distinct candidates, streamed, shardable.
struct ScaleOptions {
  VariantExpansion expansion;  // plan and scene variants per task
  int scene_layouts = 2;       // distractor layouts per variant (blockers and observations vary)
  int observation_draws = 4;   // observations drawn for one deck entry before it is given up
};

/// The generator's settings (configs/datagen/*.json).
struct GeneratorConfig {
  std::string tasks_dir;                              // task library folder; relative paths in a
                                                      // config file resolve against its folder;
                                                      // empty: <source tree>/configs/tasks
  std::vector<std::string> extra_tasks_dirs;          // more task folders, joined to tasks_dir's
                                                      // library (e.g. ../tasks-extended); relative
                                                      // paths as tasks_dir
  std::vector<std::string> tasks;                     // task names or types; empty = all in library
  std::vector<std::string> exclude_task_types;        // task names or types never drawn (e.g. the
                                                      // paper's unseen make salad, warm water,
                                                      // store egg: Table IV stays unseen)
  int count = 620;                                    // triplets to generate
  uint64_t seed = 2024;                               // random seed
  std::map<std::string, double> task_weights;         // share per task (name or type); default 1
  std::map<std::string, double> family_weights;       // share per "<family>_<e|c>"; default 1
  int extra_objects = 2;                              // up to this many distractor objects added to
                                                      // each sampled scene
  double background_state_share = 0.0;                // chance that an appliance the plan never
                                                      // touches starts open (fridge, microwave) or
                                                      // on, as the authors' scenes show them
                                                      // ("fridge (open)"); 0 = as the task file
  double seed_plan_share = 0.5;                       // with seed episodes: share of records whose
                                                      // plan comes from the seed file
  PlanStyle plan_style = PlanStyle::kCounterfactual;  // wording of plan steps
  double authors_phrasing_share = 0.0;                // share of explanations in the authors'
                                                      // templates (explain_authors), the rest in
                                                      // cohex's phrasings; 0 = cohex's only
  double missing_c_unobserved_share = 0.0;            // share of missing_c records whose
                                                      // observation shows nothing of the claim
                                                      // (unobserved_claims.h: N, as 21 of 32 of
                                                      // the authors' train pairs); 0 = always
                                                      // the evidence
  double contrast_share = 0.0;                        // share of _e records that bring a _c
                                                      // partner from the same world, step and
                                                      // claim, the run failing for another
                                                      // reason (contrast pairs: the label turns
                                                      // on the evidence alone); plain generator
                                                      // only; 0 = none
  ObservationOptions observation;                     // observation rendering
  InjectionOptions injection;                         // failure injection
  int max_attempts = 400;                             // tries per record before a cell is given up
  bool continue_after_failure = false;                // episodes (--episodes) execute the rest of
                                                      // the plan after the failure, so that
                                                      // `cohex explain` can search later steps;
                                                      // triplets are unchanged either way
  bool allow_fewer = false;                           // not a JSON key (--allow-fewer): a count
                                                      // beyond what the config can make writes
                                                      // what it makes, with a warning
  bool scale = false;                                 // the config has "scale": generate_at_scale
  ScaleOptions scale_options;                         // its settings
};

/// Reads a config object; `base_dir` resolves a relative tasks_dir. Unknown keys are errors.
GeneratorConfig parse_generator_config(const Json& doc,
                                       const std::string& source,
                                       const std::string& base_dir);

/// Reads a config file.
GeneratorConfig read_generator_config(const std::string& path);

/// The task library a config draws from: tasks_dir's (default <configs>/tasks) and every
/// extra_tasks_dirs' tasks, in that order. UserError when two share a name or task type.
std::vector<TaskSpec> read_generator_library(const GeneratorConfig& config);

/// The tasks `config` draws from, in configuration order: config.tasks (all of `library` when
/// empty) without exclude_task_types. UserError when a listed task is not in the library, is
/// also excluded, an excluded name is not in the library, or nothing is left.
std::vector<const TaskSpec*> selected_tasks(const GeneratorConfig& config,
                                            const std::vector<TaskSpec>& library);

/// The weight of every (task, family, variant) cell of `tasks`, task-major, kAllFamilies then
/// {_e, _c} within a task. UserError when a task weight names a task not in `library`.
std::vector<double> cell_weights(const GeneratorConfig& config,
                                 const std::vector<TaskSpec>& library,
                                 const std::vector<const TaskSpec*>& tasks);

/// Quotas of cells laid out as cell_weights gives them: the task totals and family-variant
/// totals are both the largest-remainder shares of `count`.
std::vector<int> apportion_cells(const std::vector<double>& weights, size_t n_tasks, int count);

/// Adds up to `max_extra` distractor objects on the task's surfaces, some beside a neighbour.
Scene randomize_scene(const Scene& base, const TaskSpec& task, int max_extra, Rng* rng);

/// The fixed openable or toggleable objects of `scene` that no step of `plan` names: those
/// set_background_states may open or switch on.
std::vector<std::string> background_appliances(const Scene& scene, const std::vector<Action>& plan);

/// Opens or switches on, each with probability `share`, the fixed appliances `plan` never names.
void set_background_states(Scene* scene, const std::vector<Action>& plan, double share, Rng* rng);

/// The plan of an injection as a triplet's plan_until_failure has it: each step up to the
/// explained one, as written, in `plan_style`.
std::vector<std::string> plan_until_failure_text(const Injection& injection, PlanStyle plan_style);

/// The triplet of an injection with its observation, explanation and pair verdicts: every
/// field but task_id, with the generator's extra fields (failure_type, variant, propositions,
/// label_reasons, cause, failure_step, explained_step, scene_variant).
Triplet build_triplet(const Injection& injection,
                      const std::vector<ObservationItem>& observation,
                      const std::string& explanation,
                      const Verdict& plan_verdict,
                      const Verdict& observation_verdict,
                      PlanStyle plan_style,
                      const std::string& variant_id);

/// One generated record with what produced it.
struct GeneratedRecord {
  Triplet triplet;                           // the authors' schema plus extra fields
  const TaskSpec* task = nullptr;            // the task it came from
  std::string scene_variant;                 // the variant id (or "seed:<k>" for a seed plan)
  Injection injection;                       // the failure, its run and the claim
  std::vector<ObservationItem> observation;  // the rendered observation with its facts
  std::string explanation_phrasing;          // "<family>/<k>" or "<family>/authors-<k>"
};

/// Totals of a generation run.
struct GenerationReport {
  int requested = 0;
  int generated = 0;
  std::map<std::string, int> rejected;  // reason → count ("label E instead of C", ...)
  std::vector<std::string> warnings;    // cells that could not be filled
  int space_estimate = -1;  // when fewer than asked were made: the largest count whose family
                            // quotas fit what was made; -1 = all were made
  std::string space_note;   // then the families that fell short: "dropped_c 52 of 620, ..."
};

/// Generates `config.count` records from `library` (restricted to config.tasks). `seeds` may
/// be null. Throws UserError when a configured task is not in the library or a weight names
/// an unknown family. A request beyond what the config can make returns fewer records, with
/// warnings and report->space_estimate.
/// `on_record`, when set, is called with the number of records accepted so far.
std::vector<GeneratedRecord> generate(const GeneratorConfig& config,
                                      const std::vector<TaskSpec>& library,
                                      const SeedPool* seeds,
                                      GenerationReport* report,
                                      const std::function<void(int)>& on_record = {});

/// The records' triplets.
std::vector<Triplet> triplets_of(const std::vector<GeneratedRecord>& records);

/// One full episode: task, plan with times, failure and explained step,
/// the scene graph before the run and after every executed step (nodes with states, edges with
/// relations), the explanation, its labels and propositions. With `continue_after_failure`
/// the rest of the plan is executed after the failure (generator::continue_after_failure) and
/// its steps and scene graphs are written too; the failure step and the labels stay those of
/// the record.
Json episode_json(const GeneratedRecord& record, bool continue_after_failure = false);

/// Labels a rendered record by the rules: returns {plan pair, observation pair} verdicts for the
/// explanation `claims` at step `step` of `episode`.
std::pair<Verdict, Verdict> label_record(const Episode& episode,
                                         int step,
                                         const std::vector<ObservationItem>& observation,
                                         const std::vector<Proposition>& claims);

/// What `cohex datagen` was asked to do.
struct DatagenOptions {
  std::string config;            // generator config file (configs/datagen/*.json)
  std::string out;               // output JSON file
  std::optional<uint64_t> seed;  // overrides the config's seed
  std::optional<int> count;      // overrides the config's count
  std::string seed_episodes;     // RoboFail JSON to sample plans and observations from
  std::vector<std::string> exclude_task_types;  // added to the config's exclude_task_types
  bool episodes = false;                        // write full episodes instead of triplets
  int shard = 0;                                // with "scale": this run's shard (0-based) ...
  int shards = 1;                               // ... of this many
  int workers = 1;                              // with "scale": threads making partitions
  bool allow_fewer = false;    // a plain config that cannot make `count` distinct records writes
                               // what it makes (with a warning) instead of exit 2
  std::function<void()> poll;  // called after each record (a "scale" config: each progress
                               // update) when set; it may throw to stop the run, which then
                               // writes nothing (the Python module's Ctrl-C check)
};

/// Reads the config and the task library, generates, and writes `out` atomically: the
/// authors' triplet schema (plus failure_type, variant, propositions, ...) or, with
/// `episodes`, a JSON array of episode_json(). Returns the report (the caller prints it).
/// UserError, writing nothing, when the config cannot make `count` distinct records (the
/// message says about how many it can), unless `allow_fewer`.
GenerationReport run_datagen(const DatagenOptions& options);

/// The report as lines for stderr: totals, the rejections by reason (not under --quiet), the
/// warnings.
std::string format_report(const GenerationReport& report, const std::string& out);

}  // namespace cohex::generator
