#pragma once
// Failure injection: the paper's four failure types as the ten families of
// the authors' CounterFactual data — wrong order and missing action (the plan is changed:
// two actions that share an argument are reversed, or an action whose effect a later one needs
// is deleted), dropped object and blocking or occupied receptacle (unexpected dynamics), and
// action failed (failed execution) — each in an entailing (_e) and a contradicting (_c)
// variant.
//
// Every injection is simulated: its run fails at a recorded step. In the _e variant the
// explanation states the failure that happened; in the _c variant it states a failure of the
// family's kind that the record's evidence refutes, while the run fails for another reason (a
// grasp or a navigation that failed, a later failed step), as RoboFail's records pair real
// failures with wrong explanations. Labels are never taken from the family: the generator
// labels every record with the proposition rules (propositions.h).

#include <optional>
#include <string>
#include <vector>

#include "generator/episode.h"
#include "generator/rng.h"
#include "generator/task_library.h"
#include "rules/propositions.h"

namespace cohex::generator {

/// The failure families of the authors' CounterFactual file (task_id suffix after autogen_).
enum class Family { kWrongOrder, kDropped, kBlocking, kActionFailed, kMissing };

/// All families in the order tables list them.
extern const std::vector<Family> kAllFamilies;

/// "wrong_order", "dropped", "blocking", "action-failed", "missing".
const char* family_name(Family family);
/// A family variant's name, as configs and reports spell it: "dropped_e", "dropped_c".
std::string family_variant_name(Family family, bool contradicting);
/// Parses family_name(); nullopt otherwise.
std::optional<Family> parse_family(const std::string& name);

/// One candidate record before rendering: the run, the step explained and the claim.
struct Injection {
  Family family = Family::kActionFailed;
  bool contradicting = false;         // the _c variant
  std::string cause;                  // the fault that happened: "swapped", "deleted", "dropped",
                                      // "blocked", "occupied", "failed", "grasp failed",
                                      // "navigation failed", "put failed", "failed later"
  std::vector<Action> plan;           // the plan that runs (reordered or shortened for wrong order
                                      // and missing), as written
  Fault fault;                        // fault.step < 0: no fault (the plan change alone fails)
  Episode episode;                    // the simulated run
  int explained_step = -1;            // the step the explanation is about: the last step of
                                      // plan_until_failure
  Proposition claim;                  // what the explanation asserts
  std::vector<Action> claim_written;  // claim.actions as the plan writes them (for text)
  int attempt = -1;                   // which simulated candidate of enumerate_injections it was
};

/// What an injection may use.
struct InjectionOptions {
  std::vector<std::string> blocker_types = {"Egg",   "Apple", "Tomato", "Book",
                                            "Bread", "Pan",   "Bowl",   "Spatula"};
  // types that may land on top of an object to be picked up
  std::vector<std::string> occupant_types = {"Cup", "Bowl", "Plate", "Apple", "Kettle"};
  // types that may already occupy a one-object receptacle
  int max_swap_distance = 3;    // wrong order: the reversed actions are at most this far apart
  bool swap_unrelated = false;  // wrong order may also reverse actions that share no argument,
                                // as the authors' do ("move to coffee machine" before "pour mug
                                // into sink"); false: only actions on a common object
  int max_props_per_step = 2;   // blockers/occupants tried per step
  bool blocking_puts = true;    // the blocking family also fills a one-object receptacle a put
                                // needs; false: it blocks pick-ups only, as all 115 of the
                                // authors' blocking records do
  // REFLECT action names the missing family may claim missing ("pick_up": the authors' 43 of
  // 44 missing records claim a pick-up missing before a put); empty = any action.
  std::vector<std::string> missing_actions;
};

/// Every injection of `family` (and variant) that the plan admits in `scene`, each simulated
/// and kept only when its run fails where recorded. `plan` must run without failure from
/// `scene` and reach `goal` (else the result is empty). Deterministic given `rng`'s state; a
/// null `rng` takes every random choice every way (enumerate_all_injections).
/// With `only_attempt` >= 0 only the candidate whose Injection::attempt it is gets simulated
/// (the random draws stay those of a full enumeration): the result is that injection or
/// nothing, at the cost of two runs instead of one per candidate.
std::vector<Injection> enumerate_injections(const Scene& scene,
                                            const std::vector<Action>& plan,
                                            const std::vector<Proposition>& goal,
                                            Family family,
                                            bool contradicting,
                                            const InjectionOptions& options,
                                            Rng* rng,
                                            int only_attempt = -1);

/// Every injection that enumerate_injections gives for some state of its rng: each random choice
/// (a missing_c claim's establisher, the step that fails later, blockers, occupants) taken every
/// way. What the plain generator can make is bounded by it (plain_space.h).
std::vector<Injection> enumerate_all_injections(const Scene& scene,
                                                const std::vector<Action>& plan,
                                                const std::vector<Proposition>& goal,
                                                Family family,
                                                bool contradicting,
                                                const InjectionOptions& options);

/// observe() of the injection's explained step. With `options.wrong_order_scene` "intended" a
/// wrong-order step is observed in intended_scene(), its gripper's sentence only where
/// gripper_sentence_relevant (the authors' wrong-order observations say it at the 34 pick-ups of
/// their 142 and nowhere else); every other observation is observe() of the step as it ran.
std::vector<ObservationItem> observe_explained_step(const Injection& injection,
                                                    const ObservationOptions& options,
                                                    Rng* rng);

/// The number of phrasings explain() knows for a family (lead-ins × cause clauses).
int phrasing_count(Family family);

/// The textual explanation of an injection in phrasing `phrasing` (0 ≤ phrasing <
/// phrasing_count): a lead-in ("The robot failed to boil water because ...", "Failure: ...")
/// around a cause clause of the family ("egg is blocking pot", "it dropped pot while moving to
/// sink"); one action-failed combination is the paper's refinement template "The robot failed
/// to complete [TASK] because it was unable to perform [ACTION] at [TIME]".
std::string explain(const Injection& injection, const std::string& task_name, int phrasing);

/// The number of the authors' explanation templates for a family: the
/// sentences of their CounterFactual file with objects, actions and the task as slots.
int authors_phrasing_count(Family family);

/// The explanation of an injection in the authors' template `phrasing` (0 ≤ phrasing <
/// authors_phrasing_count), with their wording quirks kept ("Failed to do (put_in, Mug,
/// CoffeeMachine)", "The robot fails because it turn on faucet before doing - put pot in sink",
/// "Robot failed to execute - pick up mug) because it did not do put mug on countertop before
/// executing it."). nullopt for an occupied-receptacle claim: the authors' blocking family has
/// no such sentence (their blocking records all block a pick-up).
std::optional<std::string> explain_authors(const Injection& injection,
                                           const std::string& task_name,
                                           int phrasing);

/// The paper's refinement template with its slots filled (`cohex explain` presents it too).
std::string refinement_template(const std::string& task_name,
                                const std::string& action_text,
                                const std::string& time);

}  // namespace cohex::generator
