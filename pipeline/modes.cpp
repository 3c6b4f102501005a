#include "pipeline/modes.h"

#include <utility>

namespace cohex::pipeline {
namespace {

template <typename E>
using NameTable = std::pair<E, const char*>;

// Each mode with its spelling, the experiment's four first.
constexpr NameTable<SystemMode> kModeNames[] = {
    {SystemMode::kZeroShot, "zero-shot"}, {SystemMode::kFineTune, "fine-tune"},
    {SystemMode::kRules, "rules"},        {SystemMode::kHybrid, "hybrid"},
    {SystemMode::kBaseline, "baseline"},  {SystemMode::kPretrain, "pretrain"},
};
constexpr size_t kExperimentModes = 4;

constexpr NameTable<TrainExclusion> kExclusionNames[] = {
    {TrainExclusion::kNone, ""},
    {TrainExclusion::kRoboFail, "robofail"},
    {TrainExclusion::kCounterfactual, "counterfactual"},
};

// The spelling of `value` in `table` ("?" for a value the table lacks).
template <typename E, size_t N>
const char* name_in(const NameTable<E> (&table)[N], E value) {
  for (const auto& [e, name] : table) {
    if (e == value) return name;
  }
  return "?";
}

// The value spelt `name` among the first `n` entries of `table`, or nullopt.
template <typename E, size_t N>
std::optional<E> value_in(const NameTable<E> (&table)[N], const std::string& name, size_t n = N) {
  for (size_t i = 0; i < n && i < N; ++i) {
    if (name == table[i].second) return table[i].first;
  }
  return std::nullopt;
}

}  // namespace

const char* mode_name(SystemMode mode) { return name_in(kModeNames, mode); }

std::optional<SystemMode> parse_experiment_mode(const std::string& name) {
  return value_in(kModeNames, name, kExperimentModes);
}

std::string experiment_modes_text() {
  std::string text;
  for (size_t i = 0; i < kExperimentModes; ++i) {
    if (i > 0) text += i + 1 == kExperimentModes ? " or " : ", ";
    text += kModeNames[i].second;
  }
  return text;
}

bool uses_rule_checker(SystemMode mode) {
  return mode == SystemMode::kRules || mode == SystemMode::kHybrid;
}

const char* exclusion_name(TrainExclusion exclusion) { return name_in(kExclusionNames, exclusion); }

std::optional<TrainExclusion> parse_train_exclusion(const std::string& name) {
  return value_in(kExclusionNames, name);
}

}  // namespace cohex::pipeline
