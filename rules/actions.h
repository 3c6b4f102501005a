#pragma once
// The robot's actions, named as ai2thor/REFLECT name them — navigate_to_obj,
// pick_up, put_on, put_in, toggle_on, toggle_off, open_obj, close_obj, slice_obj, crack_obj,
// pour — with their preconditions and effects on a Scene, and their rendering as plan text in
// the authors' style ("move to pot", "put pot in sink", "turn on faucet").

#include <string>
#include <vector>

#include "rules/world.h"

namespace cohex::rules {

enum class ActionKind {
  kNavigate,
  kPickUp,
  kPutOn,
  kPutIn,
  kToggleOn,
  kToggleOff,
  kOpen,
  kClose,
  kSlice,
  kCrack,
  kPour
};

/// One action with its arguments as written in a plan: an object id ("StoveBurner-4") or a
/// bare ai2thor type ("StoveBurner", "CounterTop", "BreadSliced") that is resolved against the
/// scene when the action runs.
struct Action {
  ActionKind kind = ActionKind::kNavigate;
  std::string object;  // first argument
  std::string target;  // second argument (put_on, put_in, pour), else ""

  bool operator==(const Action& o) const {
    return kind == o.kind && object == o.object && target == o.target;
  }
  bool operator!=(const Action& o) const { return !(*this == o); }
};

/// REFLECT's name of the action kind ("navigate_to_obj", "pick_up", ...).
const char* action_name(ActionKind kind);

/// put_on or put_in (REFLECT writes both for the same placement).
inline bool is_put(ActionKind kind) {
  return kind == ActionKind::kPutOn || kind == ActionKind::kPutIn;
}

/// Parses REFLECT's form "(put_in, Pot, Sink)"; UserError prefixed with `where` when the name
/// is unknown or the number of arguments is wrong.
Action parse_action(const std::string& text, const std::string& where);

/// REFLECT's form: "(put_in, Pot, Sink)".
std::string to_thor(const Action& action);

/// The functional form used inside propositions: "put_in(Pot, Sink)".
std::string to_key(const Action& action);

/// How plan steps are worded.
enum class PlanStyle {
  kCounterfactual,  // the authors' CounterFactual file: "move to pot", "turn on faucet"
  kRoboFail,        // RoboFail's: "Move to pot", "Toggle on faucet", "Pour liquid from ..."
};

/// The plan text of an action, e.g. "put pot on fourth stove burner".
std::string plan_text(const Action& action, PlanStyle style = PlanStyle::kCounterfactual);

/// The action as a gerund phrase for explanations: "putting pot on fourth stove burner".
std::string gerund_text(const Action& action);

/// The objects the action names (resolved ids when the action is resolved).
std::vector<std::string> action_objects(const Action& action);

/// The result of attempting one action.
struct StepOutcome {
  bool ok = true;      // preconditions held and the effects were applied
  std::string reason;  // why not, e.g. "egg is on top of pot" (empty when ok)
};

/// Resolves the action's arguments against the scene (Scene::resolve); arguments that name
/// nothing are kept as written (the precondition check then fails on them).
Action resolve_action(const Scene& scene, const Action& action);

/// Checks the preconditions of a resolved action: pick_up needs an empty gripper, a pickupable
/// object in reach and nothing on top of it (a plate carries what lies on it); put_on/put_in
/// need the object in hand, a receptacle in reach, open when openable, with room when it holds
/// one thing, and not running (coffee machine, toaster); toggle_on needs the object off (a
/// microwave closed); open_obj needs it closed (a microwave off); slice_obj needs a knife in
/// hand; pour needs a filled container in hand.
StepOutcome check_preconditions(const Scene& scene, const Action& resolved);

/// Applies the direct effects of a resolved action whose preconditions hold.
void apply_effects(Scene* scene, const Action& resolved);

/// The continuous dynamics after every step: a container in a sink under a running faucet
/// fills with water and is rinsed clean; an empty mug in a running coffee machine fills with
/// coffee; a running closed microwave cooks and heats what is inside; a pot or pan on a burner
/// that is on heats its water and cooks its (cracked, for eggs) contents; a running toaster
/// toasts its bread.
void apply_dynamics(Scene* scene);

/// check_preconditions, then apply_effects and apply_dynamics when they hold.
StepOutcome execute(Scene* scene, const Action& resolved);

/// Seconds the step takes in the simulated clock (navigation 8 s, manipulation 2-4 s), for
/// the "[TIME]" of explanations ("00:41").
int step_seconds(ActionKind kind);

/// "mm:ss" for a number of seconds.
std::string format_clock(int seconds);

}  // namespace cohex::rules
