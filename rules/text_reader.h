#pragma once
// Reading premise and hypothesis text back into grounded propositions: the
// inverse of pairs.cpp (premise templates), episode.cpp (observation sentences), actions.cpp
// (plan steps) and explanations.cpp (cohex's explanation phrasings), plus the terse templates of
// the authors' CounterFactual file ("Failed to do (put_in, Mug, CoffeeMachine)", "The robot
// fails because it turn on second stove burner before doing - put pot on fourth stove burner",
// "dropped mug while moving", "pot is being blocked by fridge"). The reader is strict: a text
// is read only when a whole template matches and every object it names is known, so free text
// (RoboFail's LLM explanations) comes back unread with a reason instead of a guess.

#include <optional>
#include <string>
#include <vector>

#include "rules/actions.h"
#include "rules/propositions.h"

namespace cohex::rules {

/// The argument an explanation leaves out: the authors' "did not put_in pot" names the action
/// and its object only; the rule checker fills the target from the attempted action.
extern const char* const kUnnamedArgument;

/// A text that was read, or why it could not be.
template <typename T>
struct Reading {
  std::optional<T> value;  // the reading; nullopt when the text was not understood
  std::string reason;      // why not (empty when read)
  explicit operator bool() const { return value.has_value(); }
};

/// How premises are read.
struct ReaderOptions {
  bool unknown_premise_objects = true;  // accept names outside the catalogue in premises
                                        // ("glass bottle" → GlassBottle): the authors'
                                        // observations mention ai2thor objects cohex lacks
};

/// The object id a name denotes: a catalogue display name ("fourth stove burner" →
/// "StoveBurner-4", "bread slice" → "BreadSliced"), or an ai2thor type or id in any case
/// ("TVStand", "coffeemachine", "StoveBurner-4"). With `allow_unknown`, also a short name of
/// plain words outside the catalogue, as a CamelCase id ("glass bottle" → "GlassBottle").
/// nullopt otherwise (function words such as "the", "is" or "robot" are never names).
std::optional<std::string> read_object_name(const std::string& name, bool allow_unknown);

/// One plan step or action phrase: plan text in either style ("put pot in sink", "Toggle on
/// faucet", "pour liquid from mug into sink") or REFLECT's form ("(put_in, Pot, Sink)").
Reading<Action> read_action_text(const std::string& text);

/// An observation premise: "Robot attempts to <action>. Robot sees <o1>, <o2>, ...".
struct ObservationPremise {
  Action attempt;                    // the attempted action, as written (types unresolved)
  std::vector<Proposition> facts;    // what the robot sees: gripper, states, relations
  std::vector<std::string> objects;  // every object the sentences name, first mention first
};

/// Reads one observation sentence ("nothing is inside robot gripper", "mug (filled with water
/// and clean)", "pot is below egg", "sink on the right of side table", a bare "pot") into its
/// facts; the objects it names are appended to `objects` when given.
Reading<std::vector<Proposition>> read_observation_sentence(const std::string& sentence,
                                                            const ReaderOptions& options,
                                                            std::vector<std::string>* objects);

/// Reads an observation premise (pairs.h: observation_premise); every sentence must be read.
Reading<ObservationPremise> read_observation_premise(const std::string& text,
                                                     const ReaderOptions& options = {});

/// A plan premise: "To <task type>, robot has this plan - <steps>."
struct PlanPremise {
  std::string task_type;      // e.g. "boil water"
  std::vector<Action> steps;  // the plan until the failure, as written
};

/// Reads a plan premise (pairs.h: plan_premise); every step must be read.
Reading<PlanPremise> read_plan_premise(const std::string& text, const ReaderOptions& options = {});

/// What an explanation asserts.
struct ExplanationReading {
  std::vector<Proposition> claims;  // e.g. {dropped(Pot)}; action arguments as written
  std::string form;                 // the cause template that matched, e.g. "{o:x} was dropped
                                    // by the robot" (lead-ins such as "The robot failed to boil
                                    // water because" assert nothing of their own)
};

/// Reads an explanation: a lead-in (cohex's six, the authors' "The robot fails because",
/// "Wrong plan -", ...) around one cause clause of a family, or one of the authors' whole
/// templates. Unread when no template matches or two readings disagree.
Reading<ExplanationReading> read_explanation(const std::string& text);

}  // namespace cohex::rules
