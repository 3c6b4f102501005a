#pragma once
// Episodes: executing a plan in the simulator gives the scene graph O_i after
// every step i; a Fault injects one failure into the run. The observation shown for step i
// follows the paper's filter (Sec. III-A): the objects that are arguments of the action at step
// i (with the robot gripper and what it carried) plus every object with an edge to one of
// them, rendered as the authors' sentences ("nothing is inside robot gripper", "mug (filled with
// water and clean)", "pot is on top of fourth stove burner") together with their propositions.

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "generator/rng.h"
#include "rules/actions.h"
#include "rules/propositions.h"
#include "rules/world.h"

namespace cohex::generator {

using rules::Action;
using rules::GraphEdge;
using rules::Object;
using rules::ObservationItem;
using rules::Proposition;
using rules::Relation;
using rules::Scene;

/// One change of the scene made by unexpected dynamics.
struct SceneEdit {
  std::string object;  // id of the object to move; created (type from its id) when absent
  Relation relation = Relation::kOnTop;  // inside/on_top: its new support; left_of, right_of,
                                         // beside: a spatial edge (a new object then rests
                                         // next to the target)
  std::string target;
};

/// One failure injected into a run.
struct Fault {
  int step = -1;                 // the step it affects (0-based)
  std::vector<SceneEdit> edits;  // applied just before the step (something lands on the object
                                 // to pick up, a receptacle gets occupied, ...)
  bool suppress = false;         // the action fails to execute: no effect (failed execution)
  bool drop = false;             // the held object falls to the floor during the step

  Json to_json() const;
};

/// One executed step.
struct EpisodeStep {
  Action action;        // as the plan writes it
  Action resolved;      // its arguments resolved against the scene
  bool ok = true;       // it succeeded (preconditions held, no fault)
  std::string reason;   // why it failed, e.g. "egg is on top of pot"
  int time_s = 0;       // when it began, on the simulated clock
  std::string carried;  // what the gripper held when it began
  Scene after;          // the scene graph O_i after the step
};

/// A run of a plan.
struct Episode {
  Scene initial;                   // O_0
  std::vector<Action> plan;        // the whole plan, as written
  std::vector<EpisodeStep> steps;  // executed steps, up to and including the first failure
                                   // (and the rest of the plan after continue_after_failure)
  int failure_step = -1;           // index of the first failed step; -1 when none failed
  std::vector<Proposition> unmet;  // goal facts that did not hold at the end
  bool goal_reached() const { return failure_step < 0 && unmet.empty(); }
};

/// Applies one edit; UserError (prefixed with `where`) when it names unknown objects.
void apply_edit(Scene* scene, const SceneEdit& edit, const std::string& where);

/// Runs `plan` from `scene`, stopping after the first failed step. With a fault, its edits are
/// applied before its step, and the step is suppressed (fails, no effect) or its held object
/// dropped (the step is then recorded as failed) as the fault says.
Episode run_episode(const Scene& scene,
                    const std::vector<Action>& plan,
                    const std::vector<Proposition>& goal,
                    const Fault* fault = nullptr);

/// Executes the plan's steps after the first failure of `episode` (none when it did not fail or
/// already ran to the end), appending them to its steps: the robot goes on with its plan, as
/// the paper's episodes do, so that the key-frame search (Sec. III-C) has steps after the
/// failure to look at. A later step that fails is recorded as failed and changes nothing (no
/// fault applies there); failure_step stays the first failure and `unmet` is left as it was.
void continue_after_failure(Episode* episode);

/// How observations are rendered.
struct ObservationOptions {
  int max_support_neighbours = 5;       // at most this many neighbours linked by in/on edges
  int max_spatial_neighbours = 2;       // at most this many linked only by left/right/beside edges
  int max_distractors = 0;              // up to this many sentences about unrelated objects (the
                                        // authors' observations carry such context)
  double inverse_phrasing = 0.3;        // share of edges read backwards ("pot is below egg",
                                        // "tomato is on the right of pan")
  double short_spatial_phrasing = 0.0;  // share of left/right/beside sentences without "is"
                                        // ("sink on the left of fridge"), as a quarter of the
                                        // authors' are; 0 = always with "is"
  bool shuffle = true;                  // mix the sentence order (the authors' order varies)
  std::string gripper_sentence = "always";  // "always": the gripper's sentence in every
                                            // observation; "relevant": only where the step's
                                            // outcome rests on it (gripper_sentence_relevant)
  double dropped_on_floor_share = 1.0;      // share of dropped-while-carrying steps whose fallen
                                            // object is in view (on the floor); otherwise the
                                            // observation does not show it (train.csv: 19 of 45)
  std::string wrong_order_scene = "simulated";  // what a wrong-order step's observation shows:
                                                // "simulated": the scene the failed step left;
                                                // "intended": the step's effect as if it had
                                                // succeeded (intended_scene), as the authors' do
};

/// Whether the step's outcome rests on what the gripper holds: a pick-up (was the object
/// taken?), a put whose object did not arrive (is it still held?), a move that carries
/// something (is it still there?). The authors' CounterFactual observations say the gripper's
/// state there (train.csv: in every observation of a pick-up, 167, and of a dropped family's
/// move, 87; in 57 of the 113 puts: none of the 35 that arrived, 57 of the 78 that did not, the
/// other 21 being missing_c's unobserved claims, unobserved_claims.h) and nowhere else (none of
/// the 60 toggles, opens, pours, slices and closes); the one difference: their wrong-order moves
/// never say it, carrying or not (14), so "nothing is inside robot gripper" is evidence there
/// and never filler.
bool gripper_sentence_relevant(const Scene& after,
                               const Action& resolved,
                               const std::string& carried);

/// `step.after` with the step's direct effects applied whether or not its preconditions held:
/// what the authors' wrong-order observations show at the failing step (CounterFactual file: all
/// 142 state the attempted step's effect, "pot is on top of  fourth stove burner", "plate is
/// inside robot gripper", beside context sentences; none shows it failed). The scene unchanged
/// when the step succeeded or names an object or receptacle the scene does not have.
Scene intended_scene(const EpisodeStep& step);

/// The paper's filter (Sec. III-A) on a scene graph: the action's arguments and the vertices
/// with an edge to one of them (the gripper edge excluded: the gripper is its own sentence).
struct GraphFilter {
  std::vector<std::string> arguments;           // as given
  std::vector<std::string> support_neighbours;  // linked to an argument by an in/on edge
  std::vector<std::string> spatial_neighbours;  // linked only by left/right/beside edges
};

/// Applies the filter to `edges` (uncapped; neighbours in edge order). observe() and the
/// graphical explanation (explain/) share it.
GraphFilter filter_graph(const std::vector<GraphEdge>& edges,
                         const std::vector<std::string>& arguments);

/// Whether the filtered observation states `edge`: both ends are `shown`, one of them is an
/// argument, and it is not the gripper edge.
bool shows_edge(const GraphEdge& edge,
                const std::vector<std::string>& arguments,
                const std::set<std::string>& shown);

/// The paper's observation of a step: the filtered sub-graph of `after` around the action's
/// arguments, the gripper and `carried`, rendered as sentences (plus distractors).
std::vector<ObservationItem> observe(const Scene& after,
                                     const Action& resolved,
                                     const std::string& carried,
                                     const ObservationOptions& options,
                                     Rng* rng);

/// The sentence for a state node: "mug (filled with water and clean)"; "" without states.
std::string state_sentence(const Object& object);

/// The same from a display name and state phrases (state_phrase()) as scene-graph JSON has them.
std::string state_sentence(const std::string& name, const std::vector<std::string>& phrases);

/// The sentence for an edge, optionally read backwards.
std::string edge_sentence(const GraphEdge& edge, bool inverse, bool short_form = false);

/// The fact an edge states (right_of read as left_of, the gripper edge as holding).
Proposition edge_fact(const GraphEdge& edge);

}  // namespace cohex::generator
