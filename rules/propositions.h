#pragma once
// Grounded propositions and the paper's labelling rules (paper Sec. IV-A):
// every observation, plan step and explanation is a conjunction of propositions. A pair is C
// when some proposition of the premise contradicts one of the hypothesis, E when some
// proposition of the premise entails one of the hypothesis and none contradicts, N otherwise;
// the triplet label composes the two pair labels (cohex::compose). Entailment and
// contradiction come from the world model, not from the failure family that produced the
// record.

#include <optional>
#include <string>
#include <vector>

#include "core/labels.h"
#include "rules/actions.h"
#include "rules/world.h"

namespace cohex::rules {

/// Proposition predicates.
enum class Pred {
  // Scene facts (observations and task goals).
  kHolding,       // holding(X): X is inside robot gripper
  kGripperEmpty,  // gripper_empty(): nothing is inside robot gripper
  kState,         // state(X, word), word as in state_words()
  kInside,        // inside(X, Y)
  kOnTop,         // on_top(X, Y) (also read "Y is below X")
  kLeftOf,        // left_of(X, Y) (also read "Y is on the right of X")
  kBeside,        // beside(X, Y)
  // Premise context.
  kAttempt,  // attempt(A): the observed step attempts action A
  kStep,     // step(k, A): plan step k (0-based) is action A
  // Explanation claims.
  kDropped,        // dropped(X): the robot dropped X
  kBlocking,       // blocking(B, T): B blocks T from being picked up
  kOccupied,       // occupied(R, O): receptacle R is taken by O
  kFailed,         // failed(A): action A could not be executed
  kBefore,         // before(A, B): A was done before B (first occurrences; B may be absent)
  kMissingBefore,  // missing_before(D, F): step D is missing before step F
};

/// One grounded proposition. Objects are resolved ids ("StoveBurner-4"); actions are
/// resolved actions (resolve_action).
struct Proposition {
  Pred pred = Pred::kGripperEmpty;
  std::vector<std::string> objects;  // object arguments (kState: {X, word})
  std::vector<Action> actions;       // action arguments
  int step = -1;                     // kStep only

  /// "on_top(Egg, Pot)", "state(Faucet, on)", "step(3, put_in(Pot, Sink))",
  /// "before(pick_up(Plate), put_on(Potato, Plate))".
  std::string to_string() const;
  bool operator==(const Proposition& o) const {
    return pred == o.pred && objects == o.objects && actions == o.actions && step == o.step;
  }
};

/// Parses to_string()'s form (for goals in task files and for tests). UserError prefixed with
/// `where` on bad syntax, an unknown predicate or the wrong number of arguments.
Proposition parse_proposition(const std::string& text, const std::string& where);

/// Whether a scene fact holds in the scene (goals). Non-fact predicates are false.
bool holds_in(const Scene& scene, const Proposition& fact);

/// Whether two scene facts cannot both hold: holding(X) vs gripper_empty, holding(Y) or X
/// resting anywhere; conflicting state words of one object; two different direct supports.
bool facts_conflict(const Proposition& a, const Proposition& b);

/// The fact that shows an action succeeded (pick_up X → holding(X), put X R → X in/on R,
/// toggle_on T → state(T, on), pour X → state(X, empty), ...); nullopt for navigation, whose
/// effect no observation shows.
std::optional<Proposition> effect_fact(const Action& resolved);

/// The actions whose execution undoes what `resolved` established (pick_up X ← put X
/// anywhere; open R ← close R; toggle_on T ← toggle_off T; navigation ← any navigation).
bool undoes(const Action& later, const Action& established);

/// The context of an observed step that the world-model rules may use.
struct StepContext {
  std::optional<Action> action;  // the resolved action attempted at the step
  std::string carried;           // what the robot held when the step began ("" if nothing)
};

/// A pair label with the propositions that decided it.
struct Verdict {
  Coherence label = Coherence::kN;
  std::string why;  // e.g. "holding(Pot) contradicts dropped(Pot)"; empty for N
};

/// Judges one hypothesis proposition against an observation's facts: dropped(X) is
/// contradicted by holding(X) and entailed by on_top(X, Floor) or by an empty gripper after a
/// navigation that carried X; blocking(B, T) is entailed by on_top(B, T) when T is to be picked
/// up (T not a carrier, or B furniture), contradicted by T resting on B, T held, or (unless B
/// is seen on T) B resting elsewhere or beside T; occupied(R, O) is entailed by O in/on R (R
/// holding one thing) during a put into R, contradicted by O held, beside R, or in/on other
/// furniture; failed(A) for the attempted A is entailed by a fact that conflicts with A's
/// effect (for a put of X into R also X on top of something not shown inside R; for a pour
/// also its target empty) and contradicted by the effect itself (or a pour's target filled);
/// missing_before(D, F) for the attempted F is contradicted by D's or F's effect and entailed
/// by a fact that conflicts with D's effect. Scene facts as hypotheses: equal → E, conflicting
/// → C.
Verdict judge_observation(const std::vector<Proposition>& facts,
                          const Proposition& claim,
                          const StepContext& context);

/// Judges one hypothesis proposition against a plan (its step(k, A) facts; the plan lists
/// every action done until the failure, so an action it lacks was not done): before(A, B) is
/// entailed when A's first occurrence precedes B's (or B is absent), contradicted when B's
/// precedes A's (or A is absent while B is present); missing_before(D, F) is entailed when D
/// does not occur between the last action that undid D and F's last occurrence, contradicted
/// when it does. Other claims are neutral to a plan.
Verdict judge_plan(const std::vector<Proposition>& plan_facts, const Proposition& claim);

/// The pair label of a premise (observation facts or plan facts) against all the
/// hypothesis' propositions: C if any is contradicted, else E if any is entailed, else N.
Verdict label_observation_pair(const std::vector<Proposition>& facts,
                               const std::vector<Proposition>& claims,
                               const StepContext& context);
Verdict label_plan_pair(const std::vector<Proposition>& plan_facts,
                        const std::vector<Proposition>& claims);

/// step(k, A) facts for a resolved plan.
std::vector<Proposition> plan_facts(const std::vector<Action>& resolved_plan);

/// One sentence of an observation and the facts it states.
struct ObservationItem {
  std::string sentence;            // e.g. "pot is on top of fourth stove burner"
  std::vector<Proposition> facts;  // e.g. {on_top(Pot, StoveBurner-4)}
};

}  // namespace cohex::rules
