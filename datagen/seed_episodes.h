#pragma once
// `--seed-episodes`: plans and observations sampled from a RoboFail JSON,
// as the paper built its counterfactual data from RoboFail episodes. Plan steps ("Move to
// mug", "Pour liquid from mug into sink", "put pot on fourth stove burner") are parsed back
// into actions and observation sentences ("mug (filled with water and clean)", "sink on the
// left of sofa") into propositions; the generator runs seed plans in the task's scenes and uses
// seed sentences as the context its observations carry.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "datagen/actions.h"
#include "datagen/episode.h"
#include "datagen/triplet.h"

namespace cohex::datagen {

/// The object id that a display name denotes: "fourth stove burner" → "StoveBurner-4",
/// "countertop" → "CounterTop", "bread slice" → "BreadSliced"; names outside the catalogue
/// become CamelCase ids ("towel holder" → "TowelHolder"). Empty for an empty name.
std::string id_from_display(const std::string& name);

/// Parses one plan step in either style ("Move to mug", "turn on faucet", "Pour liquid from mug
/// into sink"); nullopt when the wording or an object name is not understood.
std::optional<Action> parse_plan_text(const std::string& text);

/// Parses one observation sentence into its facts; nullopt when not understood (e.g. "house
/// plant (filled with wine)", "microwave is above plate").
std::optional<ObservationItem> parse_observation_sentence(const std::string& sentence);

/// What a RoboFail file offers, per task type (the task_id prefix).
struct SeedPool {
  std::map<std::string, std::vector<std::vector<Action>>> plans;  // distinct parsed plans
  std::map<std::string, std::vector<ObservationItem>> sentences;  // distinct parsed sentences
  int records = 0;                                                // records read
  int plans_skipped = 0;  // plans with a step that could not be parsed
};

/// Collects the parsable plans and sentences of `triplets` (a RoboFail file).
SeedPool build_seed_pool(const std::vector<Triplet>& triplets);

}  // namespace cohex::datagen
