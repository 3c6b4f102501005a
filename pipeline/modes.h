#pragma once
// The enumerated settings of experiment configs, each with its one spelling: what a system (a row
// of the results) is, and which source's pairs its training drops. results.json, results.md,
// run_info.json and the report write them as the configs spell them.

#include <optional>
#include <string>

namespace cohex::pipeline {

/// A system's mode. The first four are the values of an experiment config's "mode"; kBaseline
/// and kPretrain are rows only the report makes (a quickstart track's majority-class baseline,
/// a `cohex pretrain` run).
enum class SystemMode {
  kZeroShot,  // "zero-shot": the checkpoint's NLI head predicts; nothing is trained
  kFineTune,  // "fine-tune": trained with the system's recipe, then evaluated
  kRules,     // "rules": the rule checker labels the test text; no model
  kHybrid,    // "hybrid": the rule checker where it reads a pair, the fallback system's
              // prediction elsewhere; trains nothing
  kBaseline,  // "baseline": the majority class of the training split (report rows only)
  kPretrain,  // "pretrain": a `cohex pretrain` run (report rows only)
};

/// The mode's one spelling, wherever it is read or written.
const char* mode_name(SystemMode mode);

/// The mode an experiment config (or the results.json it made) names: zero-shot, fine-tune,
/// rules or hybrid; nullopt for any other text.
std::optional<SystemMode> parse_experiment_mode(const std::string& name);

/// The modes parse_experiment_mode accepts, as its callers' messages list them:
/// "zero-shot, fine-tune, rules or hybrid".
std::string experiment_modes_text();

/// Whether the mode labels pairs with the rule checker and loads no model (rules, hybrid).
bool uses_rule_checker(SystemMode mode);

/// Which source's pairs a system's training drops (train_data.exclude; dataset ablations,
/// Sec. V).
enum class TrainExclusion {
  kNone,            // "" (or absent): every pair is kept
  kRoboFail,        // "robofail": the RoboFail pairs are dropped
  kCounterfactual,  // "counterfactual": the counterfactual ones (task_ids with "autogen", the
                    // authors' CounterFactual records) are dropped
};

/// The exclusion's one spelling in configs and the resolved config ("" for kNone).
const char* exclusion_name(TrainExclusion exclusion);

/// The exclusion spelt `name` ("" = kNone), or nullopt.
std::optional<TrainExclusion> parse_train_exclusion(const std::string& name);

}  // namespace cohex::pipeline
