#pragma once
// Reading the authors' plan steps and observation sentences back into symbols: a display name
// into an object id, a plan step into an Action, an observation sentence into its facts. The
// rule checker's readers and the generator's seed episodes (generator/seed_episodes.h) share it.

#include <optional>
#include <string>

#include "rules/actions.h"
#include "rules/propositions.h"

namespace cohex::rules {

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

}  // namespace cohex::rules
